/* Compiles the firmware's traversal headers as C (as the kernels are) and exports their
   results, so the C++ test can check that the C build computes what the native tracers do. */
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
