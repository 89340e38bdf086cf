#include "scenes/normaliser.h"

#include "scenes/scene_error.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace scene {

Normalisation Normaliser::apply(Scene& s, float margin) {
  if (s.triangles.empty())
    throw SceneError(fmt::format("{}: the default scene has no triangles", s.source));
  if (!(margin >= 0.0f && margin < 0.5f))
    throw SceneError(fmt::format("normalisation margin {} outside [0, 0.5)", margin));
  const Aabb b = s.bounds();
  const glm::vec3 extent = b.hi - b.lo;
  const float half = 0.5f * std::max({extent.x, extent.y, extent.z});
  const auto bounds_text = [&] {
    return fmt::format("bounds ({}, {}, {}) to ({}, {}, {})", b.lo.x, b.lo.y, b.lo.z, b.hi.x,
                       b.hi.y, b.hi.z);
  };
  if (half == 0.0f)
    throw SceneError(fmt::format("{}: the scene has no extent (all vertices coincide at ({}, {}, "
                                 "{}))",
                                 s.source, b.lo.x, b.lo.y, b.lo.z));
  // The scale must be a finite, normal float: the longest side between MIN_EXTENT and
  // MAX_EXTENT (float's range, with the margin).
  const float scale = (1.0f - margin) / half;
  if (!std::isfinite(half) || !(scale >= std::numeric_limits<float>::min()))
    throw SceneError(
        fmt::format("{}: the scene is too large to scale into [-1, 1] in float: "
                    "{}, the longest side {:.4g} (at most {:.4g}); scale the model down",
                    s.source, bounds_text(), 2.0 * double(half), MAX_EXTENT));
  if (!std::isfinite(scale) || half < std::numeric_limits<float>::min())
    throw SceneError(
        fmt::format("{}: the scene is too small to scale into [-1, 1] in float: "
                    "{}, the longest side {:.4g} (at least {:.4g}); scale the model up",
                    s.source, bounds_text(), 2.0 * double(half), MIN_EXTENT));
  Normalisation n;
  n.center = 0.5f * b.lo + 0.5f * b.hi; // cannot overflow
  n.scale = scale;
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
