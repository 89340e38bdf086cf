#pragma once
/// Uniform scaling of a scene into the [-1,1] cube that the GrUG hash needs:
/// p_normalised = (p_scene - center) * scale, the longest side spanning [-1 + m, 1 - m].

#include "scenes/scene.h"

#include <glm/vec3.hpp>

namespace scene {

struct Normalisation {
  glm::vec3 center{0.0f};
  float scale = 1.0f;
  float margin = 0.0f;

  glm::vec3 to_normalised(const glm::vec3& p) const { return (p - center) * scale; }
  glm::vec3 to_scene(const glm::vec3& p) const { return p / scale + center; }
  /// A ray parameter is the same in both spaces (origin and direction both scale).
  double length_to_scene(double normalised) const { return normalised / scale; }
};

class Normaliser {
public:
  static constexpr float DEFAULT_MARGIN = 1.0f / 64.0f;
  /// Longest side of the scenes that can be scaled with a normal float scale (about 2.4e-38
  /// and 1.7e38); outside, the scene is refused naming the side and the limit.
  static constexpr double MIN_EXTENT = 2.0 * 1.1754943508222875e-38;
  static constexpr double MAX_EXTENT = 2.0 * (1.0 - 1.0 / 64.0) / 1.1754943508222875e-38;

  /// Scales `s` (triangles and camera) in place; throws SceneError for an empty scene, one
  /// whose vertices coincide, or one whose longest side is outside [MIN_EXTENT, MAX_EXTENT].
  static Normalisation apply(Scene& s, float margin = DEFAULT_MARGIN);
};

} // namespace scene
