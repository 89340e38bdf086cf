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
   t_enter is the first tmin and t_exit is tabsmax.
   t_enter is the largest of the axes' exact near-face crossings (and 0), t_exit the smallest
   of the far-face ones. Only the axis with the largest (smallest) slab estimate is searched;
   each other axis costs one projection at the current value, and a search only when it
   changes the result: crossings are monotone in t, so the outcome equals searching every
   axis (tests/grug: ClipSearchingOneAxisEqualsSearchingEveryAxis). Straight-line per axis,
   as grug_group_tmax. */
static inline int grug_clip(const float o[3], const float d[3], const float inv_d[3],
                            const float lo[3], const float hi[3], float* t_enter, float* t_exit) {
  const float o0 = o[0], o1 = o[1], o2 = o[2];
  const float d0 = d[0], d1 = d[1], d2 = d[2];
  if ((d0 == 0.0f && !(lo[0] <= o0 && o0 < hi[0])) ||
      (d1 == 0.0f && !(lo[1] <= o1 && o1 < hi[1])) || (d2 == 0.0f && !(lo[2] <= o2 && o2 < hi[2])))
    return 0;
  const float n0 = d0 > 0.0f ? lo[0] : hi[0], x0 = d0 > 0.0f ? hi[0] : lo[0];
  const float n1 = d1 > 0.0f ? lo[1] : hi[1], x1 = d1 > 0.0f ? hi[1] : lo[1];
  const float n2 = d2 > 0.0f ? lo[2] : hi[2], x2 = d2 > 0.0f ? hi[2] : lo[2];
  const float ne0 = (n0 - o0) * inv_d[0], xe0 = (x0 - o0) * inv_d[0];
  const float ne1 = (n1 - o1) * inv_d[1], xe1 = (x1 - o1) * inv_d[1];
  const float ne2 = (n2 - o2) * inv_d[2], xe2 = (x2 - o2) * inv_d[2];
  int in = -1, out = -1;
  float in_best = 0.0f, out_best = 0.0f;
  if (d0 != 0.0f) {
    in = out = 0;
    in_best = ne0;
    out_best = xe0;
  }
  if (d1 != 0.0f) {
    if (in < 0 || ne1 > in_best) {
      in = 1;
      in_best = ne1;
    }
    if (out < 0 || xe1 < out_best) {
      out = 1;
      out_best = xe1;
    }
  }
  if (d2 != 0.0f) {
    if (in < 0 || ne2 > in_best) {
      in = 2;
      in_best = ne2;
    }
    if (out < 0 || xe2 < out_best) {
      out = 2;
      out_best = xe2;
    }
  }
  float t0 = 0.0f;
  float t1 = __builtin_inff();
  if (in >= 0) {
    t0 = grug_first_crossing(in == 0   ? o0
                             : in == 1 ? o1
                                       : o2,
                             in == 0   ? d0
                             : in == 1 ? d1
                                       : d2,
                             in == 0   ? n0
                             : in == 1 ? n1
                                       : n2,
                             in_best);
    t1 = grug_first_crossing(out == 0   ? o0
                             : out == 1 ? o1
                                        : o2,
                             out == 0   ? d0
                             : out == 1 ? d1
                                        : d2,
                             out == 0   ? x0
                             : out == 1 ? x1
                                        : x2,
                             out_best);
    /* Not yet inside a slab at t0: it is entered later. Already past a far face at t1: it is
       left earlier. */
    if (in != 0 && d0 != 0.0f && !grug_crossed(o0, d0, n0, grug_traverse_bits(t0)))
      t0 = grug_first_crossing(o0, d0, n0, ne0);
    if (in != 1 && d1 != 0.0f && !grug_crossed(o1, d1, n1, grug_traverse_bits(t0)))
      t0 = grug_first_crossing(o1, d1, n1, ne1);
    if (in != 2 && d2 != 0.0f && !grug_crossed(o2, d2, n2, grug_traverse_bits(t0)))
      t0 = grug_first_crossing(o2, d2, n2, ne2);
    if (out != 0 && d0 != 0.0f && grug_crossed(o0, d0, x0, grug_traverse_bits(t1)))
      t1 = grug_first_crossing(o0, d0, x0, xe0);
    if (out != 1 && d1 != 0.0f && grug_crossed(o1, d1, x1, grug_traverse_bits(t1)))
      t1 = grug_first_crossing(o1, d1, x1, xe1);
    if (out != 2 && d2 != 0.0f && grug_crossed(o2, d2, x2, grug_traverse_bits(t1)))
      t1 = grug_first_crossing(o2, d2, x2, xe2);
  }
  *t_enter = t0;
  *t_exit = t1;
  return t0 < t1;
}

/* tmax of the group the unit returned for tmin, by definition and search: the end of the
   ray's interval in the group's box (the 24-byte box at the start of GrugGroup), i.e. the
   smallest t at which the projection has crossed one of the far faces. The axis with the
   smallest slab estimate is searched; each other axis costs one projection, and a search only
   when it crosses earlier (crossings are monotone in t, so this equals searching every axis).
   Always > tmin: for a group holding p(tmin) by construction, and raised to the next float
   otherwise (inconsistent scene data), so no input loops forever. +inf if d == 0. Not inlined:
   grug_ray_exit's two-projection check settles almost every call without it. */
__attribute__((noinline)) static float grug_group_tmax_search(const float o[3], const float d[3],
                                                              const float inv_d[3],
                                                              const GrugGroup* g, float tmin) {
  /* Straight-line per axis (no arrays indexed by the chosen axis: on RV32 those live on the
     stack and cost more than the projections). */
  const float o0 = o[0], o1 = o[1], o2 = o[2];
  const float d0 = d[0], d1 = d[1], d2 = d[2];
  const float f0 = d0 > 0.0f ? g->hi[0] : g->lo[0];
  const float f1 = d1 > 0.0f ? g->hi[1] : g->lo[1];
  const float f2 = d2 > 0.0f ? g->hi[2] : g->lo[2];
  const float e0 = (f0 - o0) * inv_d[0];
  const float e1 = (f1 - o1) * inv_d[1];
  const float e2 = (f2 - o2) * inv_d[2];
  int first = -1;
  float best = 0.0f;
  if (d0 != 0.0f) {
    first = 0;
    best = e0;
  }
  if (d1 != 0.0f && (first < 0 || e1 < best)) {
    first = 1;
    best = e1;
  }
  if (d2 != 0.0f && (first < 0 || e2 < best)) {
    first = 2;
    best = e2;
  }
  float t = __builtin_inff();
  if (first >= 0) {
    const float so = first == 0 ? o0 : first == 1 ? o1 : o2;
    const float sd = first == 0 ? d0 : first == 1 ? d1 : d2;
    const float sf = first == 0 ? f0 : first == 1 ? f1 : f2;
    t = grug_first_crossing(so, sd, sf, best);
    if (first != 0 && d0 != 0.0f && grug_crossed(o0, d0, f0, grug_traverse_bits(t)))
      t = grug_first_crossing(o0, d0, f0, e0);
    if (first != 1 && d1 != 0.0f && grug_crossed(o1, d1, f1, grug_traverse_bits(t)))
      t = grug_first_crossing(o1, d1, f1, e1);
    if (first != 2 && d2 != 0.0f && grug_crossed(o2, d2, f2, grug_traverse_bits(t)))
      t = grug_first_crossing(o2, d2, f2, e2);
  }
  if (!(t > tmin))
    t = grug_traverse_float((grug_traverse_bits(tmin) & 0x7FFFFFFFu) + 1u);
  return t;
}

/* What the exit needs of a ray, set once per ray by grug_ray_init so that the loop after each
   grug.trav only loads the group's three far faces (the paper's post-GrUG step: the group
   record, its box, a slab tmax) and checks the slab value with two projections per axis. Per
   axis: the byte offset of the far face in GrugGroup (lo for d < 0, else hi), the slab
   estimate's reciprocal (1 / d; +inf for d == 0, whose estimate (hi - o) * inf is then +inf)
   and up = d >= 0, so that "p(t) has crossed the far face" is (p < face) != up for every
   axis: an axis with d == 0 keeps p = o < hi and never crosses. */
typedef struct GrugRay {
  const float* o; /* the ray's arrays, for the search */
  const float* d;
  const float* inv_d;
  float o0, o1, o2, d0, d1, d2;
  float inv_far0, inv_far1, inv_far2; /* 1 / d, +inf where d == 0 */
  uint32_t far0, far1, far2;          /* byte offsets of the far faces in GrugGroup */
  uint32_t up0, up1, up2;             /* d >= 0 */
} GrugRay;

/* Straight-line per axis, scalars only: the kernel keeps the whole record in registers. */
static inline void grug_ray_init(GrugRay* r, const float o[3], const float d[3],
                                 const float inv_d[3]) {
  r->o = o;
  r->d = d;
  r->inv_d = inv_d;
  r->o0 = o[0];
  r->o1 = o[1];
  r->o2 = o[2];
  r->d0 = d[0];
  r->d1 = d[1];
  r->d2 = d[2];
  r->inv_far0 = d[0] == 0.0f ? __builtin_inff() : inv_d[0];
  r->inv_far1 = d[1] == 0.0f ? __builtin_inff() : inv_d[1];
  r->inv_far2 = d[2] == 0.0f ? __builtin_inff() : inv_d[2];
  r->far0 = d[0] < 0.0f ? 0u : 12u; /* lo[0] : hi[0] */
  r->far1 = d[1] < 0.0f ? 4u : 16u;
  r->far2 = d[2] < 0.0f ? 8u : 20u;
  r->up0 = d[0] >= 0.0f;
  r->up1 = d[1] >= 0.0f;
  r->up2 = d[2] >= 0.0f;
}

/* Whether p(t) has crossed any of the far faces f0, f1, f2: false below the exact exit, true
   from it on (each axis is monotone in t). */
static inline uint32_t grug_ray_left(const GrugRay* r, float f0, float f1, float f2, float t) {
  const uint32_t c0 = (uint32_t)(grug_project(r->o0, r->d0, t) < f0) ^ r->up0;
  const uint32_t c1 = (uint32_t)(grug_project(r->o1, r->d1, t) < f1) ^ r->up1;
  const uint32_t c2 = (uint32_t)(grug_project(r->o2, r->d2, t) < f2) ^ r->up2;
  return c0 | c1 | c2;
}

/* Floats the exit check walks from the slab estimate before it gives up to the search. */
#define GRUG_RAY_EXIT_WALK 4

/* grug_group_tmax_search's result (exact, > tmin), for a ray prepared by grug_ray_init. A float
   t is the exit exactly when the ray has left the box at t and not at the float below it
   (grug_ray_left is monotone). The smallest slab estimate is within a few floats of the exit:
   walk from it, down while the float below has left too, else up until one has left (three
   projections a step; usually one or two steps), and only a walk longer than
   GRUG_RAY_EXIT_WALK (or an estimate <= tmin, infinite or NaN) runs the search. Always
   inlined: with more loops calling it (the BVH-subtree and any-hit loops) GCC would call it out
   of line, which made the GrUG kernel's software part 35 % more instructions. */
__attribute__((always_inline)) static inline float grug_ray_exit(const GrugRay* r,
                                                                 const GrugGroup* g, float tmin) {
  const char* base = (const char*)g;
  const float f0 = *(const float*)(const void*)(base + r->far0);
  const float f1 = *(const float*)(const void*)(base + r->far1);
  const float f2 = *(const float*)(const void*)(base + r->far2);
  float t = (f0 - r->o0) * r->inv_far0;
  const float e1 = (f1 - r->o1) * r->inv_far1;
  const float e2 = (f2 - r->o2) * r->inv_far2;
  if (e1 < t)
    t = e1;
  if (e2 < t)
    t = e2;
  if (t > tmin && t < __builtin_inff()) {
    uint32_t bits = grug_traverse_bits(t);
    if (grug_ray_left(r, f0, f1, f2, t)) {
      for (int i = 0; i < GRUG_RAY_EXIT_WALK; ++i) {
        const float below = grug_traverse_float(bits - 1u);
        if (!(below > tmin))
          break;
        if (!grug_ray_left(r, f0, f1, f2, below))
          return grug_traverse_float(bits);
        --bits;
      }
    } else {
      for (int i = 0; i < GRUG_RAY_EXIT_WALK; ++i) {
        ++bits;
        if (grug_ray_left(r, f0, f1, f2, grug_traverse_float(bits)))
          return grug_traverse_float(bits);
      }
    }
  }
  return grug_group_tmax_search(r->o, r->d, r->inv_d, g, tmin);
}

/* grug_ray_exit for a ray given as arrays (tests and one-off callers). */
static inline float grug_group_tmax(const float o[3], const float d[3], const float inv_d[3],
                                    const GrugGroup* g, float tmin) {
  GrugRay r;
  grug_ray_init(&r, o, d, inv_d);
  return grug_ray_exit(&r, g, tmin);
}

#endif
