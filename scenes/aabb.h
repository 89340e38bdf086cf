#pragma once
/// Axis-aligned box in float, empty when lo > hi on any axis.

#include <glm/vec3.hpp>

#include <algorithm>
#include <limits>

namespace scene {

struct Aabb {
  glm::vec3 lo{std::numeric_limits<float>::infinity()};
  glm::vec3 hi{-std::numeric_limits<float>::infinity()};

  void extend(const glm::vec3& p) {
    lo = glm::vec3(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
    hi = glm::vec3(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
  }
  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  /// Surface area (0 for an empty box).
  float area() const {
    if (empty())
      return 0.0f;
    const glm::vec3 e = hi - lo;
    return 2.0f * (e.x * e.y + e.y * e.z + e.z * e.x);
  }
  Aabb intersection(const Aabb& o) const {
    Aabb r;
    for (int k = 0; k < 3; ++k) {
      r.lo[k] = std::max(lo[k], o.lo[k]);
      r.hi[k] = std::min(hi[k], o.hi[k]);
    }
    return r;
  }
};

} // namespace scene
