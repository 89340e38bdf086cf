#pragma once
/// Camera options shared by the commands that trace a scene: the glTF camera when the file
/// has one, else one that frames the scene; --camera-pos/--camera-target (scene units) and
/// --fov override it.

#include "scenes/camera.h"
#include "scenes/scene_compiler.h"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace cli {

struct CameraOptions {
  std::vector<float> position, target; ///< scene units; empty: not given
  float fov_deg = 0.0f;                ///< 0: not given

  /// Adds --camera-pos, --camera-target and --fov to `cmd`.
  void add_to(CLI::App& cmd);
  bool overridden() const { return !position.empty() || !target.empty() || fov_deg > 0.0f; }
  /// The camera for `cs` at `width` x `height`; `source` gets "glTF", "default" or
  /// "command line".
  scene::Camera resolve(const scene::CompiledScene& cs, uint32_t width, uint32_t height,
                        scene::CameraSpec& spec, std::string& source) const;
};

} // namespace cli
