#pragma once
/// A loaded scene: a triangle soup in world (or, after normalisation, normalised)
/// coordinates, with the camera the file asked for when it had one.

#include "scenes/aabb.h"

#include <glm/vec3.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace scene {

using Triangle = std::array<glm::vec3, 3>;

/// A perspective camera: eye, a point looked at, the up vector and the vertical field of view.
struct CameraSpec {
  glm::vec3 position{0.0f, 0.0f, 3.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float yfov_deg = 45.0f;
  /// The view's point light for shadow rays (run.light auto; the view table's "light").
  std::optional<glm::vec3> light;
};

struct Scene {
  std::string source; ///< file the scene came from (for messages)
  std::vector<Triangle> triangles;
  std::optional<CameraSpec> camera; ///< from the file, when it has a perspective camera

  Aabb bounds() const;
};

} // namespace scene
