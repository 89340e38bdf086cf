/* Compiles the firmware's traversal headers as C (as the kernels are) and exports their
   results, so the C++ test can check that the C build computes what the native tracers do. */
#include "firmware/include/bvh_traverse.h"
#include "firmware/include/grug_traverse.h"
#include "firmware/include/kd_traverse.h"

float grug_traverse_c_group_tmax(const float o[3], const float d[3], const GrugGroup* g,
                                 float tmin) {
  float inv_d[3];
  grug_inverse(d, inv_d);
  return grug_group_tmax(o, d, inv_d, g, tmin);
}

int grug_traverse_c_kd(const GrugKdNode* nodes, const uint32_t* indices,
                       const GrugWaldTriangle* tris, uint32_t root, const float lo[3],
                       const float hi[3], const float o[3], const float d[3], GrugHit* hit) {
  float inv_d[3];
  float t0;
  float t1;
  KdTraverseCounts c = {0u, 0u, 0u};
  grug_inverse(d, inv_d);
  if (!kd_clip_box(o, d, inv_d, lo, hi, &t0, &t1))
    return 0;
  return kd_traverse(nodes, indices, tris, root, o, d, inv_d, t0, t1, 0.0f, __builtin_inff(), hit,
                     &c);
}

/* kd_occluded from the root over [t_lo, t_hi] (the ray clipped to the box and to [t_lo, t_hi]
   as KdTracer::occluded does); *counts gets inner steps, leaves and tests. */
int grug_traverse_c_kd_occluded(const GrugKdNode* nodes, const uint32_t* indices,
                                const GrugWaldTriangle* tris, uint32_t root, const float lo[3],
                                const float hi[3], const float o[3], const float d[3], float t_lo,
                                float t_hi, uint32_t counts[3]) {
  float inv_d[3];
  float t0;
  float t1;
  KdTraverseCounts c = {0u, 0u, 0u};
  int hit = 0;
  grug_inverse(d, inv_d);
  if (kd_clip_box(o, d, inv_d, lo, hi, &t0, &t1)) {
    if (t0 < t_lo)
      t0 = t_lo;
    if (t1 > t_hi)
      t1 = t_hi;
    if (t0 <= t1)
      hit = kd_occluded(nodes, indices, tris, root, o, d, inv_d, t0, t1, t_lo, t_hi, &c);
  }
  counts[0] = c.inner_steps;
  counts[1] = c.leaves;
  counts[2] = c.tests;
  return hit;
}

/* bvh_traverse over [t_lo, t_hi] from the root; *counts as above. */
int grug_traverse_c_bvh(const GrugBvhNode* nodes, const uint32_t* indices,
                        const GrugWaldTriangle* tris, uint32_t root, const float o[3],
                        const float d[3], float t_lo, float t_hi, GrugHit* hit,
                        uint32_t counts[3]) {
  float inv_d[3];
  KdTraverseCounts c = {0u, 0u, 0u};
  grug_inverse(d, inv_d);
  const int found = bvh_traverse(nodes, indices, tris, root, o, d, inv_d, t_lo, t_hi, hit, &c);
  counts[0] = c.inner_steps;
  counts[1] = c.leaves;
  counts[2] = c.tests;
  return found;
}

/* bvh_occluded over [t_lo, t_hi] from the root; *counts as above. */
int grug_traverse_c_bvh_occluded(const GrugBvhNode* nodes, const uint32_t* indices,
                                 const GrugWaldTriangle* tris, uint32_t root, const float o[3],
                                 const float d[3], float t_lo, float t_hi, uint32_t counts[3]) {
  float inv_d[3];
  KdTraverseCounts c = {0u, 0u, 0u};
  grug_inverse(d, inv_d);
  const int hit = bvh_occluded(nodes, indices, tris, root, o, d, inv_d, t_lo, t_hi, &c);
  counts[0] = c.inner_steps;
  counts[1] = c.leaves;
  counts[2] = c.tests;
  return hit;
}
