#include "models/cli/camera_options.h"
#include "models/cli/data_file.h"

#include "scenes/scene_error.h"
#include "scenes/view_table.h"

#include <fmt/format.h>

#include <filesystem>

namespace cli {

std::string builtin_view_table() {
  return data_file(std::filesystem::path("scenes") / "views.json");
}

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

scene::Camera CameraOptions::resolve(const scene::CompiledScene& cs, const std::string& scene_path,
                                     const std::string& views, uint32_t width, uint32_t height,
                                     scene::CameraSpec& spec, std::string& source) const {
  std::optional<scene::CameraSpec> listed;
  if (!cs.scene.camera && !views.empty())
    listed = scene::ViewTable::load_file(views).find(scene_path);
  if (cs.scene.camera) {
    spec = *cs.scene.camera;
    source = "glTF";
  } else if (listed) {
    spec = *listed;
    spec.position = cs.norm.to_normalised(spec.position);
    spec.target = cs.norm.to_normalised(spec.target);
    if (spec.light)
      spec.light = cs.norm.to_normalised(*spec.light);
    source = "view table";
  } else {
    spec = scene::Camera::frame(cs.kd_bounds);
    source = "framed";
  }
  if (overridden())
    source = "command line";
  if (position.size() == 3)
    spec.position = cs.norm.to_normalised({position[0], position[1], position[2]});
  if (target.size() == 3)
    spec.target = cs.norm.to_normalised({target[0], target[1], target[2]});
  if (fov_deg > 0.0f)
    spec.yfov_deg = fov_deg;
  try {
    return scene::Camera(spec, width, height);
  } catch (const scene::SceneError& e) {
    // Name where the camera came from; a command-line position is in scene units.
    std::string from = source == "glTF"         ? cs.scene.source + ": glTF camera"
                       : source == "view table" ? "view table '" + views + "' camera"
                       : source == "framed"     ? "default camera"
                                                : "--camera-pos/--camera-target/--fov";
    if (position.size() == 3 || target.size() == 3) {
      const float reach = scene::Camera::MAX_POSITION / cs.norm.scale;
      from += fmt::format(" (scene units; the camera may be up to {} from the scene centre "
                          "({}, {}, {}) on an axis)",
                          reach, cs.norm.center.x, cs.norm.center.y, cs.norm.center.z);
    }
    throw scene::SceneError(from + ": " + e.what());
  }
}

} // namespace cli
