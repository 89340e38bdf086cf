#pragma once
/// Wald's projection-method triangle test (thesis 2004, sec. 7.1) on GrugWaldTriangle
/// records. The per-ray test is the firmware's own, `wald_intersect` from
/// firmware/include/wald_intersect.h; the precomputation runs in double, rounded once.

#include "firmware/include/grug_layout.h"
#include "scenes/ray.h"
#include "scenes/scene.h"

#include <vector>

namespace scene {

class WaldTriangle {
public:
  /// The record of triangle `id`; `ok` is false for a degenerate (zero-area) triangle,
  /// which is then never hit.
  static GrugWaldTriangle make(const Triangle& tri, uint32_t id, bool& ok);
  /// Records for every triangle (degenerate ones get a record that never hits).
  static std::vector<GrugWaldTriangle> make_all(const std::vector<Triangle>& tris,
                                                std::vector<uint8_t>* degenerate = nullptr);

  /// Updates `t_best` and returns true when the ray hits `w` at t in [t_lo, t_hi], t < t_best
  /// (wald_intersect).
  static bool intersect(const GrugWaldTriangle& w, const Ray& ray, float t_lo, float t_hi,
                        float& t_best);
};

} // namespace scene
