#pragma once
/// Camera options shared by the commands that trace a scene: the glTF camera when the file
/// has one, else the scene's entry of the view table (scenes/views.json), else one that frames
/// the scene; --camera-pos/--camera-target (scene units) and --fov override it.

#include "scenes/camera.h"
#include "scenes/scene_compiler.h"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace cli {

/// The built-in view table, scenes/views.json beside the executable or in ../share/grugsim
/// (data_file.h); empty when it is absent.
std::string builtin_view_table();

struct CameraOptions {
  std::vector<float> position, target; ///< scene units; empty: not given
  float fov_deg = 0.0f;                ///< 0: not given

  /// Adds --camera-pos, --camera-target and --fov to `cmd`.
  void add_to(CLI::App& cmd);
  bool overridden() const { return !position.empty() || !target.empty() || fov_deg > 0.0f; }
  /// The camera for `cs` (loaded from `scene_path`) at `width` x `height`; `views` is a view
  /// table file, empty for none. `source` gets "glTF", "view table", "framed" or
  /// "command line".
  scene::Camera resolve(const scene::CompiledScene& cs, const std::string& scene_path,
                        const std::string& views, uint32_t width, uint32_t height,
                        scene::CameraSpec& spec, std::string& source) const;
};

} // namespace cli
