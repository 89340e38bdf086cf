#pragma once
/// Reference GrUG traversal (paper Algorithm 1): clip the ray to [-1,1]^3; repeatedly hash
/// p = o + tmin * d to a cell (software model of the hardware hash), read the cell's group,
/// take tmax from the group box, traverse the group's kd subtree over [tmin, tmax] and
/// continue with tmin = tmax on a miss. Plain float arithmetic, as the firmware computes it.

#include "scenes/grug_builder.h"
#include "scenes/kd_tracer.h"

namespace scene {

class GrugTracer {
public:
  /// When p lies on the exit face of its hashed group (tmax <= tmin), the hash point is
  /// moved forward by (tmin + 1) * NUDGE, doubled up to NUDGE_TRIES times.
  static constexpr float NUDGE = 0x1p-20f;
  static constexpr int NUDGE_TRIES = 8;

  GrugTracer(const GrugStructure& g, const std::vector<GrugWaldTriangle>& tris)
      : m_g(g), m_kd(g.subtrees.nodes, g.subtrees.indices, tris) {}

  /// Exact model of the hardware hash for one axis: clamp(floor((x + 1) / 2 * N), 0, N - 1).
  static uint32_t cell_index(float x, uint32_t grid);
  /// Exit parameter of the ray from a group box (far planes only); +inf if d == 0.
  static float exit_t(const GrugGroup& g, const Ray& ray, const float inv_d[3]);

  Hit trace(const Ray& ray, TraceCounters& c) const;

private:
  const GrugStructure& m_g;
  KdTracer m_kd;
};

} // namespace scene
