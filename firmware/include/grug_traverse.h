/* GrUG traversal arithmetic (paper Algorithm 1) shared by the firmware kernel and the native
   reference tracer (scenes/grug_tracer.cpp), so that both compute the same tenter, tabsmax,
   tmax and next tmin bit for bit. Documented in docs/isa.md, "GrUG traversal rule".

   The rule: the unit hashes p(t) = fma(d, t, o) per axis, and a box of whole cells holds the
   points with lo <= p < hi on every axis (the hash puts a cell boundary into the cell above
   it). Rounding makes fma monotone in t, so the floats t >= 0 whose p(t) lies in a box form
   one interval [enter, exit). Every boundary below is that interval's EXACT end -- the
   smallest float t at which p(t) has crossed the face -- found by a search on the float's bit
   pattern around the slab estimate (face - o) * inv_d. Hence:
     - tenter, tabsmax: the interval of the scene box [-1, 1)^3;
     - tmax of the group hashed at tmin: the end of that group's interval, > tmin;
     - next tmin = tmax: p(tmin) is outside the group just left, inside the scene box while
       tmin < tabsmax, so the unit returns the next group along the ray.
   Each group is visited once, in ray order, and the last tmax is tabsmax: the loop ends after
   at most as many iterations as groups the ray crosses. No nudging, no iteration budget.

   C and C++ include this file; static inline, fixed-width types, build with
   -ffp-contract=off (the only fused operation is grug_project's explicit fma). */
#ifndef GRUG_TRAVERSE_H
#define GRUG_TRAVERSE_H

#include <stdint.h>

#include "grug_insn.h"
#include "grug_layout.h"

#define GRUG_TRAVERSE_INF_BITS 0x7F800000u

static inline uint32_t grug_traverse_bits(float f) {
  uint32_t u;
  __builtin_memcpy(&u, &f, sizeof u);
  return u;
}

static inline float grug_traverse_float(uint32_t u) {
  float f;
  __builtin_memcpy(&f, &u, sizeof f);
  return f;
}

/* Whether the unit's projection at t (t >= 0, given by its bit pattern) has crossed `face`
   on this axis in the ray's direction: p >= face for d > 0, p < face for d < 0 (d != 0).
   False up to some float t, true from it on (fma is monotone in t). */
static inline int grug_crossed(float o, float d, float face, uint32_t t_bits) {
  const float p = grug_project(o, d, grug_traverse_float(t_bits));
  return d > 0.0f ? p >= face : p < face;
}

/* The smallest float t in [0, +inf] with grug_crossed(o, d, face, t) (d != 0): exact, and
   independent of `estimate`, which only sets where the search starts (a slab value
   (face - o) * inv_d is within a few ulps, so the search costs 2-4 projections). Gallop
   away from the estimate in doubling ulp steps to bracket the crossing, then bisect the bit
   patterns (non-negative floats order like their patterns). +inf if never crossed (only for
   a non-finite origin). */
static inline float grug_first_crossing(float o, float d, float face, float estimate) {
  uint32_t hi = 0u; /* a negative or NaN estimate starts at 0 */
  uint32_t lo = 0u;
  uint32_t step = 1u;
  if (estimate > 0.0f)
    hi = grug_traverse_bits(estimate); /* +inf included */
  if (grug_crossed(o, d, face, hi)) {
    for (;;) { /* down until not crossed */
      if (hi == 0u)
        return 0.0f;
      lo = hi > step ? hi - step : 0u;
      if (!grug_crossed(o, d, face, lo))
        break;
      hi = lo;
      step <<= 1;
    }
  } else {
    lo = hi;
    for (;;) { /* up until crossed */
      if (lo == GRUG_TRAVERSE_INF_BITS)
        return __builtin_inff();
      hi = GRUG_TRAVERSE_INF_BITS - lo > step ? lo + step : GRUG_TRAVERSE_INF_BITS;
      if (grug_crossed(o, d, face, hi))
        break;
      lo = hi;
      step <<= 1;
    }
  }
  /* not crossed at lo, crossed at hi */
  while (hi - lo > 1u) {
    const uint32_t mid = lo + ((hi - lo) >> 1);
    if (grug_crossed(o, d, face, mid))
      hi = mid;
    else
      lo = mid;
  }
  return grug_traverse_float(hi);
}

/* 1 / d per axis (-0.0 gives -inf), the reciprocals of the slab estimates and the kd-tree
   split distances. */
static inline void grug_inverse(const float d[3], float inv_d[3]) {
  inv_d[0] = 1.0f / d[0];
  inv_d[1] = 1.0f / d[1];
  inv_d[2] = 1.0f / d[2];
}

/* The ray's interval [*t_enter, *t_exit) of floats t >= 0 whose projection lies in the
   half-open box [lo, hi) on every axis; nonzero when it is not empty. An axis with d == 0
   (either sign) keeps p = o: inside for every t or for none. For the scene box [-1, 1)^3,
   t_enter is the first tmin and t_exit is tabsmax. */
static inline int grug_clip(const float o[3], const float d[3], const float inv_d[3],
                            const float lo[3], const float hi[3], float* t_enter, float* t_exit) {
  float t0 = 0.0f;
  float t1 = __builtin_inff();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0f) {
      if (!(lo[a] <= o[a] && o[a] < hi[a]))
        return 0;
      continue;
    }
    const float near_face = d[a] > 0.0f ? lo[a] : hi[a];
    const float far_face = d[a] > 0.0f ? hi[a] : lo[a];
    const float enter = grug_first_crossing(o[a], d[a], near_face, (near_face - o[a]) * inv_d[a]);
    const float leave = grug_first_crossing(o[a], d[a], far_face, (far_face - o[a]) * inv_d[a]);
    if (enter > t0)
      t0 = enter;
    if (leave < t1)
      t1 = leave;
  }
  *t_enter = t0;
  *t_exit = t1;
  return t0 < t1;
}

/* tmax of the group the unit returned for tmin: the end of the ray's interval in the group's
   box (the 24-byte box at the start of GrugGroup), i.e. the smallest t at which the projection
   has crossed one of the far faces. This is also the next tmin. The axis with the smallest
   slab estimate is searched first; another axis costs one projection unless it crosses
   earlier. Always > tmin: for a group holding p(tmin) by construction, and raised to the next
   float otherwise (inconsistent scene data), so no input loops forever. +inf if d == 0. */
static inline float grug_group_tmax(const float o[3], const float d[3], const float inv_d[3],
                                    const GrugGroup* g, float tmin) {
  float face[3] = {0.0f, 0.0f, 0.0f};
  float estimate[3] = {0.0f, 0.0f, 0.0f};
  int first = -1;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0f)
      continue;
    face[a] = d[a] > 0.0f ? g->hi[a] : g->lo[a];
    estimate[a] = (face[a] - o[a]) * inv_d[a];
    if (first < 0 || estimate[a] < estimate[first])
      first = a;
  }
  float t = __builtin_inff();
  if (first >= 0) {
    t = grug_first_crossing(o[first], d[first], face[first], estimate[first]);
    for (int a = 0; a < 3; ++a) {
      if (a != first && d[a] != 0.0f && grug_crossed(o[a], d[a], face[a], grug_traverse_bits(t)))
        t = grug_first_crossing(o[a], d[a], face[a], estimate[a]);
    }
  }
  if (!(t > tmin))
    t = grug_traverse_float((grug_traverse_bits(tmin) & 0x7FFFFFFFu) + 1u);
  return t;
}

#endif
