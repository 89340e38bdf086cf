#include "scenes/grug_tracer.h"

#include "firmware/include/grug_traverse.h"
#include "models/grug_core/grug_hash.h"
#include "models/grug_core/grug_projection.h"

namespace scene {

uint32_t GrugTracer::unit_cell(const Ray& ray, float t, uint32_t grid_log2, grug::CellOrder order) {
  const unsigned drop = grug::HASH_AXIS_BITS - grid_log2;
  uint32_t index[3];
  for (int k = 0; k < 3; ++k) {
    const float p = grug::project_axis(ray.o[k], ray.d[k], t);
    index[k] = grug::hash_axis_512(grug::float_bits(p)).index >> drop;
  }
  return grug::cell_id_log2(index[0], index[1], index[2], grid_log2, order);
}

Hit GrugTracer::trace(const Ray& ray, TraceCounters& c, std::vector<GrugStep>* steps) const {
  Hit hit;
  float inv_d[3];
  grug_inverse(ray.d, inv_d);
  float t_min, t_abs_max;
  if (!KdTracer::clip_box(ray, inv_d, &m_bounds.lo.x, &m_bounds.hi.x, t_min, t_abs_max))
    return hit;
  GrugRay r;
  grug_ray_init(&r, ray.o, ray.d, inv_d);
  // At least one step: a ray that meets the box in one point (a flat scene, a box edge) can
  // still hit a triangle there.
  do {
    const uint32_t cell = unit_cell(ray, t_min, m_g.grid_log2, m_g.cell_order);
    const uint32_t index = m_g.entry(cell);
    const GrugGroup& group = m_g.groups[index];
    const float t_max = grug_ray_exit(&r, &group, t_min);
    ++c.groups;
    if (steps)
      steps->push_back(GrugStep{t_min, t_max, cell, index});
    if (group.tri_count > 0 &&
        (m_g.subtree == SubtreeKind::BVH
             ? m_bvh.traverse(group.root, ray, inv_d, t_min, t_max, hit, c)
             : m_kd.traverse(group.root, ray, inv_d, t_min, t_max, t_min, t_max, hit, c)))
      return hit;
    t_min = t_max;
  } while (t_min < t_abs_max);
  return hit;
}

bool GrugTracer::occluded(const Ray& ray, float t_lo, float t_hi, TraceCounters& c) const {
  float inv_d[3];
  grug_inverse(ray.d, inv_d);
  float t_enter, t_abs_max;
  if (!KdTracer::clip_box(ray, inv_d, &m_bounds.lo.x, &m_bounds.hi.x, t_enter, t_abs_max))
    return false;
  float t_min = t_enter < t_lo ? t_lo : t_enter;
  if (!(t_min <= t_abs_max && t_min <= t_hi))
    return false;
  GrugRay r;
  grug_ray_init(&r, ray.o, ray.d, inv_d);
  do {
    const uint32_t cell = unit_cell(ray, t_min, m_g.grid_log2, m_g.cell_order);
    const GrugGroup& group = m_g.groups[m_g.entry(cell)];
    const float t_max = grug_ray_exit(&r, &group, t_min);
    ++c.groups;
    const float t_end = t_max < t_hi ? t_max : t_hi;
    if (group.tri_count > 0 &&
        (m_g.subtree == SubtreeKind::BVH
             ? m_bvh.occluded_in(group.root, ray, inv_d, t_min, t_end, c)
             : m_kd.occluded_in(group.root, ray, inv_d, t_min, t_end, t_min, t_end, c)))
      return true;
    t_min = t_max;
  } while (t_min < t_abs_max && t_min <= t_hi);
  return false;
}

} // namespace scene
