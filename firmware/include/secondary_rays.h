/* The secondary rays of a primary hit (docs/frame.md, "Secondary rays"), shared by the frame
   kernels and the native reference (models/frame/secondary.cpp), so that both trace the same
   rays bit for bit: the hit point, the geometric normal turned toward the incoming ray, a
   shadow ray toward a point light, and ambient-occlusion rays cosine-distributed about the
   normal, their directions from a counter-based hash of (seed, pixel, ray index).

   Only +, -, *, / and sqrt, which IEEE 754 rounds correctly on every host: no libm (the
   host's and picolibc's sinf differ). C and C++ include this file; static inline,
   fixed-width types, build with -ffp-contract=off. */
#ifndef GRUG_SECONDARY_RAYS_H
#define GRUG_SECONDARY_RAYS_H

#include <stdint.h>

#include "grug_layout.h"

/* A 32-bit integer hash with full avalanche (Wellons' lowbias32). */
static inline uint32_t grug_sec_hash(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

/* The top 24 bits of `h` as a float in [0, 1). */
static inline float grug_sec_unit(uint32_t h) {
  return (float)(h >> 8) * (1.0f / 16777216.0f);
}

/* sin and cos of x in [-pi/4, pi/4]: Taylor polynomials to x^11 and x^12 (errors below 3e-9
   and 2e-10 there, under a float's rounding), in Horner form. */
static inline void grug_sec_sincos(float x, float* s, float* c) {
  const float x2 = x * x;
  *s = x * (1.0f + x2 * (-1.0f / 6.0f +
                         x2 * (1.0f / 120.0f +
                               x2 * (-1.0f / 5040.0f +
                                     x2 * (1.0f / 362880.0f + x2 * (-1.0f / 39916800.0f))))));
  *c = 1.0f +
       x2 * (-0.5f + x2 * (1.0f / 24.0f +
                           x2 * (-1.0f / 720.0f +
                                 x2 * (1.0f / 40320.0f +
                                       x2 * (-1.0f / 3628800.0f + x2 * (1.0f / 479001600.0f))))));
}

/* The hit point o + t d, per component, unfused. */
static inline void grug_sec_hit_point(const float o[3], const float d[3], float t, float p[3]) {
  for (int k = 0; k < 3; ++k)
    p[k] = o[k] + t * d[k];
}

/* The unit geometric normal of triangle `w`, turned against the ray direction d (so that it
   points to the side the ray came from). Wald's record keeps the normal divided by its k
   component: n[k] = 1, n[u] = n_u, n[v] = n_v. */
static inline void grug_sec_normal(const GrugWaldTriangle* w, const float d[3], float n[3]) {
  const uint32_t k = w->k;
  const uint32_t u = k == 2u ? 0u : k + 1u;
  const uint32_t v = k == 0u ? 2u : k - 1u;
  float m[3];
  m[k] = 1.0f;
  m[u] = w->n_u;
  m[v] = w->n_v;
  const float len = __builtin_sqrtf(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
  const float facing = m[0] * d[0] + m[1] * d[1] + m[2] * d[2];
  const float s = facing > 0.0f ? -1.0f / len : 1.0f / len;
  for (int i = 0; i < 3; ++i)
    n[i] = m[i] * s;
}

/* The shadow ray from p toward `light`: its unit direction in dir and the light's distance
   in *t_light. Zero when the light is behind the surface (n . (light - p) <= 0) or at p: then
   no ray is traced and the point is in its own shadow. */
static inline int grug_sec_shadow_ray(const float p[3], const float n[3], const float light[3],
                                      float dir[3], float* t_light) {
  float v[3];
  for (int k = 0; k < 3; ++k)
    v[k] = light[k] - p[k];
  const float facing = n[0] * v[0] + n[1] * v[1] + n[2] * v[2];
  const float len = __builtin_sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(facing > 0.0f) || !(len > 0.0f))
    return 0;
  for (int k = 0; k < 3; ++k)
    dir[k] = v[k] / len;
  *t_light = len;
  return 1;
}

/* Ambient-occlusion ray `j` of `pixel`: a unit direction about the unit normal n with density
   cos(theta) / pi. Two uniform numbers from the hash map to the unit disk (Shirley and Chiu's
   concentric map) and up to the hemisphere (Malley's method); the frame about n is Duff et
   al.'s (2017). */
static inline void grug_sec_ao_dir(const float n[3], uint32_t seed, uint32_t pixel, uint32_t j,
                                   float dir[3]) {
  const uint32_t h = grug_sec_hash(seed ^ grug_sec_hash(pixel ^ grug_sec_hash(j)));
  const float a = 2.0f * grug_sec_unit(h) - 1.0f;
  const float b = 2.0f * grug_sec_unit(grug_sec_hash(h)) - 1.0f;
  float x = 0.0f, y = 0.0f;
  if (a != 0.0f || b != 0.0f) {
    const float pi_4 = 0.785398163397448f;
    float s, c;
    if (__builtin_fabsf(a) > __builtin_fabsf(b)) { /* phi = pi/4 * b/a */
      grug_sec_sincos(pi_4 * (b / a), &s, &c);
      x = a * c;
      y = a * s;
    } else { /* phi = pi/2 - pi/4 * a/b: cos phi = sin(pi/4 a/b), sin phi = cos(pi/4 a/b) */
      grug_sec_sincos(pi_4 * (a / b), &s, &c);
      x = b * s;
      y = b * c;
    }
  }
  const float r2 = x * x + y * y;
  const float z = r2 < 1.0f ? __builtin_sqrtf(1.0f - r2) : 0.0f;
  const float sign = __builtin_copysignf(1.0f, n[2]);
  const float e = -1.0f / (sign + n[2]);
  const float f = n[0] * n[1] * e;
  const float t[3] = {1.0f + sign * n[0] * n[0] * e, sign * f, -sign * n[0]};
  const float bt[3] = {f, sign + n[1] * n[1] * e, -n[1]};
  for (int k = 0; k < 3; ++k)
    dir[k] = x * t[k] + y * bt[k] + z * n[k];
}

#endif
