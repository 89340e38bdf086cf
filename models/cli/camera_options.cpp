#include "models/cli/camera_options.h"

namespace cli {

void CameraOptions::add_to(CLI::App& cmd) {
  cmd.add_option("--camera-pos", position, "camera position x,y,z (scene units)")
      ->delimiter(',')
      ->expected(3);
  cmd.add_option("--camera-target", target, "camera target x,y,z (scene units)")
      ->delimiter(',')
      ->expected(3);
  cmd.add_option("--fov", fov_deg, "vertical field of view in degrees")
      ->check(CLI::Range(0.01f, 179.0f));
}

scene::Camera CameraOptions::resolve(const scene::CompiledScene& cs, uint32_t width,
                                     uint32_t height, scene::CameraSpec& spec,
                                     std::string& source) const {
  spec = cs.scene.camera ? *cs.scene.camera : scene::Camera::frame(cs.kd_bounds);
  source = overridden() ? "command line" : cs.scene.camera ? "glTF" : "default";
  if (position.size() == 3)
    spec.position = cs.norm.to_normalised({position[0], position[1], position[2]});
  if (target.size() == 3)
    spec.target = cs.norm.to_normalised({target[0], target[1], target[2]});
  if (fov_deg > 0.0f)
    spec.yfov_deg = fov_deg;
  return scene::Camera(spec, width, height);
}

} // namespace cli
