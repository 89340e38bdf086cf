/* Wald's projection-method ray/triangle test (Wald's thesis 2004, sec. 7.1) on the
   precomputed GrugWaldTriangle record, shared by the firmware kernels and the native
   reference tracers (scenes/wald_triangle.cpp) so that both compute the same t bit for bit.
   Plain float arithmetic, left to right as written; build with -ffp-contract=off. */
#ifndef WALD_INTERSECT_H
#define WALD_INTERSECT_H

#include <stdint.h>

#include "grug_layout.h"

/* Nonzero, and *t_best updated, when the ray o + t d hits `w` at t in [t_lo, t_hi] with
   t < *t_best. A degenerate record (n_u = n_v = 0, b_d = c_d = -1) never hits. */
static inline int wald_intersect(const GrugWaldTriangle* w, const float o[3], const float d[3],
                                 float t_lo, float t_hi, float* t_best) {
  const uint32_t k = w->k;
  const uint32_t u = k == 2u ? 0u : k + 1u;
  const uint32_t v = k == 0u ? 2u : k - 1u;
  const float den = d[k] + w->n_u * d[u] + w->n_v * d[v];
  const float nd = 1.0f / den;
  const float f = (w->n_d - o[k] - w->n_u * o[u] - w->n_v * o[v]) * nd;
  if (!(f >= t_lo && f <= t_hi && f < *t_best))
    return 0;
  const float hu = o[u] + f * d[u];
  const float hv = o[v] + f * d[v];
  const float beta = hu * w->b_nu + hv * w->b_nv + w->b_d;
  if (!(beta >= 0.0f))
    return 0;
  const float gamma = hu * w->c_nu + hv * w->c_nv + w->c_d;
  if (!(gamma >= 0.0f))
    return 0;
  if (!(beta + gamma <= 1.0f))
    return 0;
  *t_best = f;
  return 1;
}

#endif
