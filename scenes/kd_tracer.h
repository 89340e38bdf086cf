#pragma once
/// Reference kd-tree traversal, the algorithm of the firmware kernel: stack-based front-to-back
/// traversal (pbrt / Radius-CUDA style) with Wald intersection. The per-ray arithmetic is the
/// firmware's own (firmware/include/kd_traverse.h), so the RV32IMF kernel matches it bit for bit.

#include "firmware/include/grug_layout.h"
#include "scenes/ray.h"

#include <cstdint>
#include <vector>

namespace scene {

struct TraceCounters {
  uint64_t inner_steps = 0;
  uint64_t leaves = 0;
  uint64_t tests = 0;
  uint64_t groups = 0; ///< GrUG iterations
};

class KdTracer {
public:
  /// Deeper than any tree the builder makes (depth <= 60): one entry per level at most
  /// (KD_TRAVERSE_STACK in kd_traverse.h).
  static constexpr int STACK_SIZE = 64;

  KdTracer(const std::vector<GrugKdNode>& nodes, const std::vector<uint32_t>& indices,
           const std::vector<GrugWaldTriangle>& tris)
      : m_nodes(nodes), m_indices(indices), m_tris(tris) {}

  /// Closest hit with t in [t_lo, t_hi] inside the tree at `root` over the ray interval
  /// [t0, t1]; `hit.t` is updated only by a closer hit.
  bool traverse(uint32_t root, const Ray& ray, const float inv_d[3], float t0, float t1, float t_lo,
                float t_hi, Hit& hit, TraceCounters& c) const;

  /// Full trace from the root: the ray clipped to `bounds`, hits with t >= 0.
  Hit trace(uint32_t root, const float bounds_lo[3], const float bounds_hi[3], const Ray& ray,
            TraceCounters& c) const;

  /// Whether a triangle of the tree at `root` is hit with t in [t_lo, t_hi], the nodes visited
  /// over the ray interval [t0, t1] (kd_occluded).
  bool occluded_in(uint32_t root, const Ray& ray, const float inv_d[3], float t0, float t1,
                   float t_lo, float t_hi, TraceCounters& c) const;
  /// Any hit with t in [t_lo, t_hi] (0 <= t_lo) from the root: the ray clipped to `bounds` and
  /// to [t_lo, t_hi], so only the nodes over that interval are visited.
  bool occluded(uint32_t root, const float bounds_lo[3], const float bounds_hi[3], const Ray& ray,
                float t_lo, float t_hi, TraceCounters& c) const;

  /// Slab test of a ray against a box (kd_clip_box); false when it misses or lies outside
  /// [0, inf).
  static bool clip_box(const Ray& ray, const float inv_d[3], const float lo[3], const float hi[3],
                       float& t0, float& t1);
  /// inv_d = 1 / d per axis (grug_inverse).
  static void inverse(const Ray& ray, float inv_d[3]);

private:
  const std::vector<GrugKdNode>& m_nodes;
  const std::vector<uint32_t>& m_indices;
  const std::vector<GrugWaldTriangle>& m_tris;
};

} // namespace scene
