#include "scenes/kd_tracer.h"

#include "firmware/include/grug_traverse.h"
#include "firmware/include/kd_traverse.h"

#include <limits>

namespace scene {

static_assert(KdTracer::STACK_SIZE == KD_TRAVERSE_STACK, "one stack depth for both");

void KdTracer::inverse(const Ray& ray, float inv_d[3]) {
  grug_inverse(ray.d, inv_d);
}

bool KdTracer::clip_box(const Ray& ray, const float inv_d[3], const float lo[3], const float hi[3],
                        float& t0, float& t1) {
  return kd_clip_box(ray.o, ray.d, inv_d, lo, hi, &t0, &t1) != 0;
}

bool KdTracer::traverse(uint32_t root, const Ray& ray, const float inv_d[3], float t0, float t1,
                        float t_lo, float t_hi, Hit& hit, TraceCounters& c) const {
  GrugHit h{hit.t, hit.tri};
  KdTraverseCounts n{0, 0, 0};
  const bool found = kd_traverse(m_nodes.data(), m_indices.data(), m_tris.data(), root, ray.o,
                                 ray.d, inv_d, t0, t1, t_lo, t_hi, &h, &n) != 0;
  c.inner_steps += n.inner_steps;
  c.leaves += n.leaves;
  c.tests += n.tests;
  if (found) {
    hit.t = h.t;
    hit.tri = h.tri_id;
  }
  return found;
}

Hit KdTracer::trace(uint32_t root, const float bounds_lo[3], const float bounds_hi[3],
                    const Ray& ray, TraceCounters& c) const {
  Hit hit;
  float inv_d[3];
  inverse(ray, inv_d);
  float t0, t1;
  if (!clip_box(ray, inv_d, bounds_lo, bounds_hi, t0, t1))
    return hit;
  traverse(root, ray, inv_d, t0, t1, 0.0f, std::numeric_limits<float>::infinity(), hit, c);
  return hit;
}

bool KdTracer::occluded_in(uint32_t root, const Ray& ray, const float inv_d[3], float t0, float t1,
                           float t_lo, float t_hi, TraceCounters& c) const {
  KdTraverseCounts n{0, 0, 0};
  const bool hit = kd_occluded(m_nodes.data(), m_indices.data(), m_tris.data(), root, ray.o, ray.d,
                               inv_d, t0, t1, t_lo, t_hi, &n) != 0;
  c.inner_steps += n.inner_steps;
  c.leaves += n.leaves;
  c.tests += n.tests;
  return hit;
}

bool KdTracer::occluded(uint32_t root, const float bounds_lo[3], const float bounds_hi[3],
                        const Ray& ray, float t_lo, float t_hi, TraceCounters& c) const {
  float inv_d[3];
  inverse(ray, inv_d);
  float t0, t1;
  if (!clip_box(ray, inv_d, bounds_lo, bounds_hi, t0, t1))
    return false;
  if (t0 < t_lo)
    t0 = t_lo;
  if (t1 > t_hi)
    t1 = t_hi;
  if (!(t0 <= t1))
    return false;
  return occluded_in(root, ray, inv_d, t0, t1, t_lo, t_hi, c);
}

} // namespace scene
