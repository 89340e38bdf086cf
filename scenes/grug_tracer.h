#pragma once
/// Reference GrUG traversal (paper Algorithm 1), computing exactly what the GrUG unit and the
/// firmware kernel compute: the unit's fused projection and bit-accurate hash
/// (models/grug_core/grug_projection.h, grug_hash.h) for the group at tmin, and the firmware's own
/// scene clip (the kd-tree kernel's slab clip to the scene box), tmax and progress rule
/// (firmware/include/grug_traverse.h) and group-subtree traversal (firmware/include/kd_traverse.h,
/// or bvh_traverse.h for a structure with BVH subtrees). See docs/scene.md, "Reference tracers".

#include "scenes/bvh_tracer.h"
#include "scenes/grug_builder.h"
#include "scenes/kd_tracer.h"

#include <vector>

namespace scene {

/// One iteration of the loop: the group the unit returns for t_min, and its exit t_max.
struct GrugStep {
  float t_min;
  float t_max;
  uint32_t cell;  ///< cell id hashed from the projection at t_min
  uint32_t group; ///< index into GrugStructure::groups
};

class GrugTracer {
public:
  /// `bounds`: the scene box the ray is clipped to first (the normalised triangles' bounds,
  /// CompiledScene::kd_bounds, as the kernels get it in the boot descriptor).
  GrugTracer(const GrugStructure& g, const std::vector<GrugWaldTriangle>& tris, const Aabb& bounds)
      : m_g(g), m_kd(g.subtrees.nodes, g.subtrees.indices, tris),
        m_bvh(g.bvh_subtrees.nodes, g.bvh_subtrees.indices, tris), m_bounds(bounds) {}

  /// Cell id the unit hashes for o + t * d (grug::project_axis, grug::hash_axis_512 with the
  /// low bits dropped for grids below 512, then grug::cell_id in `order`).
  static uint32_t unit_cell(const Ray& ray, float t, uint32_t grid_log2,
                            grug::CellOrder order = grug::CellOrder::XMAJOR);

  /// Closest hit; with `steps`, every iteration of the loop is appended to it.
  Hit trace(const Ray& ray, TraceCounters& c, std::vector<GrugStep>* steps = nullptr) const;

  /// Any hit with t in [t_lo, t_hi] (0 <= t_lo): trace's loop from the group at
  /// max(scene entry, t_lo), each group's subtree asked for an occluder in
  /// [tmin, min(tmax, t_hi)], until one answers or tmin passes t_hi or the scene's exit.
  bool occluded(const Ray& ray, float t_lo, float t_hi, TraceCounters& c) const;

private:
  const GrugStructure& m_g;
  KdTracer m_kd;
  BvhTracer m_bvh;
  Aabb m_bounds;
};

} // namespace scene
