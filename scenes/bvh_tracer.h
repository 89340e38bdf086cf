#pragma once
/// Reference BVH traversal, the algorithm of the firmware's BVH kernels: stack-based ordered
/// traversal (nearer child first) with Wald intersection. The per-ray arithmetic is the
/// firmware's own (firmware/include/bvh_traverse.h), so an RV32IMF kernel matches it bit for bit.

#include "firmware/include/grug_layout.h"
#include "scenes/kd_tracer.h"
#include "scenes/ray.h"

#include <cstdint>
#include <vector>

namespace scene {

class BvhTracer {
public:
  /// Deeper than any tree the builder makes (BvhBuilder::MAX_DEPTH): one pending child per
  /// level (BVH_TRAVERSE_STACK in bvh_traverse.h).
  static constexpr int STACK_SIZE = 64;

  BvhTracer(const std::vector<GrugBvhNode>& nodes, const std::vector<uint32_t>& indices,
            const std::vector<GrugWaldTriangle>& tris)
      : m_nodes(nodes), m_indices(indices), m_tris(tris) {}

  /// Closest hit with t in [t_lo, t_hi] (t_lo >= 0) in the tree at `root`; `hit.t` is updated
  /// only by a closer hit (bvh_traverse).
  bool traverse(uint32_t root, const Ray& ray, const float inv_d[3], float t_lo, float t_hi,
                Hit& hit, TraceCounters& c) const;
  /// Whether a triangle of the tree at `root` is hit with t in [t_lo, t_hi] (bvh_occluded).
  bool occluded_in(uint32_t root, const Ray& ray, const float inv_d[3], float t_lo, float t_hi,
                   TraceCounters& c) const;

  /// Full trace from the root as KdTracer::trace: a ray that misses the box `bounds` misses,
  /// else the closest hit with t >= 0.
  Hit trace(uint32_t root, const float bounds_lo[3], const float bounds_hi[3], const Ray& ray,
            TraceCounters& c) const;
  /// Any hit with t in [t_lo, t_hi] (0 <= t_lo) of a ray that meets the box `bounds`.
  bool occluded(uint32_t root, const float bounds_lo[3], const float bounds_hi[3], const Ray& ray,
                float t_lo, float t_hi, TraceCounters& c) const;

private:
  const std::vector<GrugBvhNode>& m_nodes;
  const std::vector<uint32_t>& m_indices;
  const std::vector<GrugWaldTriangle>& m_tris;
};

} // namespace scene
