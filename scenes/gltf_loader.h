#pragma once
/// glTF 2.0 loading (.glb and .gltf with external or data-URI buffers) into a triangle soup.
/// Every accessor, buffer view and index is validated before any memory is touched; a bad
/// file throws SceneError naming the file and the field (e.g. "accessors[3].count").

#include "scenes/scene.h"

#include <cstdint>
#include <string>
#include <vector>

namespace scene {

class GltfLoader {
public:
  /// Files larger than this are refused before they are read.
  static constexpr uint64_t MAX_FILE_BYTES = uint64_t{1} << 31;
  /// Scenes with more triangles are refused (instancing could otherwise multiply a small
  /// file into an unbounded triangle list).
  static constexpr uint64_t MAX_TRIANGLES = uint64_t{1} << 25;
  /// Deepest nesting of JSON arrays and objects accepted; deeper files are refused before
  /// the JSON parser (which recurses per level) sees them. glTF itself needs about 6.
  static constexpr uint32_t MAX_JSON_DEPTH = 128;

  /// Loads every mesh of the default scene with node transforms applied.
  static Scene load_file(const std::string& path);
  /// The same from bytes; `name` is used in messages, `base_dir` resolves external URIs
  /// (empty: external URIs are refused).
  static Scene load_memory(const std::vector<uint8_t>& bytes, const std::string& name,
                           const std::string& base_dir, uint64_t max_triangles = MAX_TRIANGLES);
};

} // namespace scene
