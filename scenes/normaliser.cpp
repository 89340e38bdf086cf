#include "scenes/normaliser.h"

#include "scenes/scene_error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace scene {

Normalisation Normaliser::apply(Scene& s, float margin) {
  if (s.triangles.empty())
    throw SceneError(fmt::format("{}: the default scene has no triangles", s.source));
  if (!(margin >= 0.0f && margin < 0.5f))
    throw SceneError(fmt::format("normalisation margin {} outside [0, 0.5)", margin));
  const Aabb b = s.bounds();
  const glm::vec3 extent = b.hi - b.lo;
  const float half = 0.5f * std::max({extent.x, extent.y, extent.z});
  if (!(half > 0.0f) || !std::isfinite(half))
    throw SceneError(fmt::format("{}: the scene has no extent (all vertices coincide)", s.source));
  Normalisation n;
  n.center = 0.5f * (b.lo + b.hi);
  n.scale = (1.0f - margin) / half;
  n.margin = margin;
  for (Triangle& t : s.triangles)
    for (glm::vec3& v : t) {
      v = n.to_normalised(v);
      for (int k = 0; k < 3; ++k)
        v[k] = std::clamp(v[k], -1.0f, 1.0f); // guards the last ulp of rounding
    }
  if (s.camera) {
    s.camera->position = n.to_normalised(s.camera->position);
    s.camera->target = n.to_normalised(s.camera->target);
  }
  return n;
}

} // namespace scene
