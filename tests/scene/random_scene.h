#pragma once
/// Deterministic random triangle soups inside [-1,1]^3 for builder and tracer tests.

#include "scenes/scene.h"

#include <random>
#include <vector>

namespace scene_test {

/// `n` triangles of edge up to `size` around uniform random centres (seeded).
inline std::vector<scene::Triangle> random_triangles(size_t n, float size, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> centre(-0.95f, 0.95f), offset(-size, size);
  std::vector<scene::Triangle> tris(n);
  for (auto& t : tris) {
    const glm::vec3 c(centre(rng), centre(rng), centre(rng));
    for (auto& v : t) {
      v = c + glm::vec3(offset(rng), offset(rng), offset(rng));
      for (int k = 0; k < 3; ++k)
        v[k] = std::min(1.0f, std::max(-1.0f, v[k]));
    }
  }
  return tris;
}

} // namespace scene_test
