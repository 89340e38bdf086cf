#include "scenes/kd_tracer.h"

#include "scenes/wald_triangle.h"

#include <cstring>
#include <limits>

namespace scene {

void KdTracer::inverse(const Ray& ray, float inv_d[3]) {
  for (int k = 0; k < 3; ++k)
    inv_d[k] = 1.0f / ray.d[k];
}

bool KdTracer::clip_box(const Ray& ray, const float inv_d[3], const float lo[3], const float hi[3],
                        float& t0, float& t1) {
  t0 = 0.0f;
  t1 = std::numeric_limits<float>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (ray.d[k] == 0.0f) {
      if (ray.o[k] < lo[k] || ray.o[k] > hi[k])
        return false;
      continue;
    }
    float tn = (lo[k] - ray.o[k]) * inv_d[k];
    float tf = (hi[k] - ray.o[k]) * inv_d[k];
    if (tn > tf) {
      const float s = tn;
      tn = tf;
      tf = s;
    }
    if (tn > t0)
      t0 = tn;
    if (tf < t1)
      t1 = tf;
  }
  return t0 <= t1;
}

bool KdTracer::traverse(uint32_t root, const Ray& ray, const float inv_d[3], float t0, float t1,
                        float t_lo, float t_hi, Hit& hit, TraceCounters& c) const {
  struct Entry {
    uint32_t node;
    float t0, t1;
  };
  Entry stack[STACK_SIZE];
  int sp = 0;
  uint32_t node = root;
  float best = hit.hit() ? hit.t : std::numeric_limits<float>::infinity();
  bool found = false;
  for (;;) {
    if (best < t0)
      break;
    const GrugKdNode n = m_nodes[node];
    const uint32_t axis = n.info & GRUG_KD_AXIS_MASK;
    if (axis != GRUG_KD_LEAF) {
      ++c.inner_steps;
      float split;
      std::memcpy(&split, &n.data, 4);
      const uint32_t child = n.info >> GRUG_KD_SHIFT;
      const bool below_first = ray.o[axis] < split || (ray.o[axis] == split && ray.d[axis] <= 0.0f);
      const uint32_t first = below_first ? child : child + 1;
      const uint32_t second = below_first ? child + 1 : child;
      if (ray.d[axis] == 0.0f) {
        node = first;
        continue;
      }
      const float t_split = (split - ray.o[axis]) * inv_d[axis];
      if (t_split > t1 || t_split <= 0.0f) {
        node = first;
      } else if (t_split < t0) {
        node = second;
      } else {
        if (sp < STACK_SIZE)
          stack[sp++] = {second, t_split, t1};
        node = first;
        t1 = t_split;
      }
      continue;
    }
    ++c.leaves;
    const uint32_t first = n.data;
    const uint32_t count = n.info >> GRUG_KD_SHIFT;
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t id = m_indices[first + i];
      ++c.tests;
      if (WaldTriangle::intersect(m_tris[id], ray, t_lo, t_hi, best)) {
        hit.t = best;
        hit.tri = m_tris[id].tri_id;
        found = true;
      }
    }
    if (sp == 0)
      break;
    --sp;
    node = stack[sp].node;
    t0 = stack[sp].t0;
    t1 = stack[sp].t1;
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

} // namespace scene
