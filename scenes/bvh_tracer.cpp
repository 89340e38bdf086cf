#include "scenes/bvh_tracer.h"

#include "firmware/include/bvh_traverse.h"
#include "scenes/bvh_builder.h"

#include <limits>

namespace scene {

static_assert(BvhTracer::STACK_SIZE == BVH_TRAVERSE_STACK, "one stack depth for both");
static_assert(BvhBuilder::MAX_DEPTH <= BVH_TRAVERSE_STACK,
              "a tree of the builder's depth cannot overflow the stack");

namespace {

void add(TraceCounters& c, const KdTraverseCounts& n) {
  c.inner_steps += n.inner_steps;
  c.leaves += n.leaves;
  c.tests += n.tests;
}

} // namespace

bool BvhTracer::traverse(uint32_t root, const Ray& ray, const float inv_d[3], float t_lo,
                         float t_hi, Hit& hit, TraceCounters& c) const {
  GrugHit h{hit.t, hit.tri};
  KdTraverseCounts n{0, 0, 0};
  const bool found = bvh_traverse(m_nodes.data(), m_indices.data(), m_tris.data(), root, ray.o,
                                  ray.d, inv_d, t_lo, t_hi, &h, &n) != 0;
  add(c, n);
  if (found) {
    hit.t = h.t;
    hit.tri = h.tri_id;
  }
  return found;
}

bool BvhTracer::occluded_in(uint32_t root, const Ray& ray, const float inv_d[3], float t_lo,
                            float t_hi, TraceCounters& c) const {
  KdTraverseCounts n{0, 0, 0};
  const bool hit = bvh_occluded(m_nodes.data(), m_indices.data(), m_tris.data(), root, ray.o, ray.d,
                                inv_d, t_lo, t_hi, &n) != 0;
  add(c, n);
  return hit;
}

Hit BvhTracer::trace(uint32_t root, const float bounds_lo[3], const float bounds_hi[3],
                     const Ray& ray, TraceCounters& c) const {
  Hit hit;
  float inv_d[3];
  KdTracer::inverse(ray, inv_d);
  float t0, t1;
  if (!KdTracer::clip_box(ray, inv_d, bounds_lo, bounds_hi, t0, t1))
    return hit;
  traverse(root, ray, inv_d, 0.0f, std::numeric_limits<float>::infinity(), hit, c);
  return hit;
}

bool BvhTracer::occluded(uint32_t root, const float bounds_lo[3], const float bounds_hi[3],
                         const Ray& ray, float t_lo, float t_hi, TraceCounters& c) const {
  float inv_d[3];
  KdTracer::inverse(ray, inv_d);
  float t0, t1;
  if (!KdTracer::clip_box(ray, inv_d, bounds_lo, bounds_hi, t0, t1))
    return false;
  return occluded_in(root, ray, inv_d, t_lo, t_hi, c);
}

} // namespace scene
