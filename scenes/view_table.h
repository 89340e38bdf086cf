#pragma once
/// Per-scene default views (scenes/views.json): a camera in scene units for a benchmark scene,
/// looked up by the scene file's name, for scenes whose file has no glTF camera and whose
/// representative view is not the outside framing (interior scenes such as the BART kitchen).

#include "scenes/camera.h"

#include <optional>
#include <string>

namespace scene {

class ViewTable {
public:
  /// Reads `table` (a JSON object keyed by file name); throws SceneError naming the file and
  /// the entry on a malformed table.
  static ViewTable load_file(const std::string& table);

  /// The view for `scene_path`'s file name (scene units), if the table lists it.
  std::optional<CameraSpec> find(const std::string& scene_path) const;

private:
  std::string m_path;
  std::string m_text;
};

} // namespace scene
