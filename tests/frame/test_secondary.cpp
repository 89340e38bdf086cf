// The secondary rays' arithmetic (firmware/include/secondary_rays.h), which the kernels and the
// native reference share: the polynomial sine and cosine, the normal, the shadow ray and the
// cosine distribution of the ambient-occlusion directions; the run.* keys and their block.
#include "firmware/include/secondary_rays.h"
#include "models/frame/frame_run.h"
#include "models/frame/secondary.h"
#include "tlm/config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace {

float dot(const float a[3], const float b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

TEST(SecondaryRays, SinCosWithinAFloatsRoundingOnTheirRange) {
  for (int i = -1000; i <= 1000; ++i) {
    const float x = 0.785398163f * static_cast<float>(i) / 1000.0f;
    float s, c;
    grug_sec_sincos(x, &s, &c);
    EXPECT_NEAR(s, std::sin(double(x)), 2e-7) << x;
    EXPECT_NEAR(c, std::cos(double(x)), 2e-7) << x;
  }
}

TEST(SecondaryRays, NormalIsUnitAndFacesTheRay) {
  // A triangle in the plane z = 0.5: Wald's record with k = 2 (n = (n_u, n_v, 1) = (0, 0, 1)).
  GrugWaldTriangle w{};
  w.k = 2;
  const float down[3] = {0.1f, 0.2f, -1.0f}, up[3] = {0.0f, 0.0f, 2.0f};
  float n[3];
  grug_sec_normal(&w, down, n);
  EXPECT_FLOAT_EQ(n[2], 1.0f); // toward the ray's origin, above the plane
  grug_sec_normal(&w, up, n);
  EXPECT_FLOAT_EQ(n[2], -1.0f);
  w.k = 0; // n = (1, n_u, n_v) with u = y, v = z
  w.n_u = 1.0f;
  w.n_v = 1.0f;
  grug_sec_normal(&w, down, n);
  EXPECT_NEAR(dot(n, n), 1.0f, 1e-6f);
  EXPECT_LT(dot(n, down), 0.0f);
}

TEST(SecondaryRays, ShadowRayOnlyTowardALightInFront) {
  const float p[3] = {0.0f, 0.0f, 0.0f}, n[3] = {0.0f, 1.0f, 0.0f};
  const float above[3] = {0.0f, 3.0f, 4.0f}, below[3] = {0.0f, -1.0f, 0.0f};
  float dir[3], t = 0.0f;
  ASSERT_TRUE(grug_sec_shadow_ray(p, n, above, dir, &t));
  EXPECT_FLOAT_EQ(t, 5.0f);
  EXPECT_FLOAT_EQ(dir[1], 0.6f);
  EXPECT_FLOAT_EQ(dir[2], 0.8f);
  EXPECT_FALSE(grug_sec_shadow_ray(p, n, below, dir, &t));
  EXPECT_FALSE(grug_sec_shadow_ray(p, n, p, dir, &t)); // the light at the point itself
}

// Cosine-weighted directions: unit, in the normal's hemisphere, E[cos] = 2/3 and
// E[cos^2] = 1/2; the same (seed, pixel, j) gives the same bits, another pixel another ray.
TEST(SecondaryRays, AoDirectionsAreCosineDistributedAboutTheNormal) {
  const float normals[][3] = {
      {0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, -1.0f}, {0.6f, 0.0f, 0.8f}, {-0.48f, 0.6f, -0.64f}};
  for (const auto& n : normals) {
    double sum = 0.0, sum2 = 0.0;
    const uint32_t samples = 200000;
    for (uint32_t i = 0; i < samples; ++i) {
      float d[3];
      grug_sec_ao_dir(n, 1u, i / 4, i % 4, d);
      ASSERT_NEAR(dot(d, d), 1.0f, 2e-6f) << i;
      const float c = dot(d, n);
      ASSERT_GE(c, -1e-6f) << i;
      sum += c;
      sum2 += double(c) * c;
    }
    EXPECT_NEAR(sum / samples, 2.0 / 3.0, 3e-3);
    EXPECT_NEAR(sum2 / samples, 0.5, 3e-3);
  }
  float a[3], b[3], c[3];
  const float n[3] = {0.0f, 1.0f, 0.0f};
  grug_sec_ao_dir(n, 7u, 123u, 2u, a);
  grug_sec_ao_dir(n, 7u, 123u, 2u, b);
  grug_sec_ao_dir(n, 7u, 124u, 2u, c);
  EXPECT_EQ(std::memcmp(a, b, sizeof a), 0);
  EXPECT_NE(std::memcmp(a, c, sizeof a), 0);
}

TEST(SecondaryRays, KeysAreCheckedAndTheLightNormalised) {
  vp::Config c;
  c.set_from_string("run.shadows=true");
  c.set_from_string("run.ao_rays=4");
  c.set_from_string("run.light=1,2,3");
  const frame::SecondarySettings s = frame::SecondarySettings::from_config(c);
  EXPECT_TRUE(s.enabled());
  EXPECT_EQ(s.per_hit(), 5u);
  scene::CompiledScene cs;
  cs.norm.center = glm::vec3(1.0f, 0.0f, 0.0f);
  cs.norm.scale = 0.5f;
  const GrugSecondary b = frame::secondary_block(s, cs);
  EXPECT_EQ(b.shadow_rays, 1u);
  EXPECT_EQ(b.ao_rays, 4u);
  EXPECT_FLOAT_EQ(b.light[0], 0.0f);
  EXPECT_FLOAT_EQ(b.light[1], 1.0f);
  EXPECT_FLOAT_EQ(b.light[2], 1.5f);
  vp::Config defaults;
  EXPECT_FALSE(frame::SecondarySettings::from_config(defaults).enabled());
  for (const char* bad :
       {"run.light=1,2", "run.light=1,2,x", "run.light=1,2,3,4", "run.light=inf,0,0",
        "run.ao_rays=65", "run.ao_distance=0", "run.secondary_tnear=-1"}) {
    vp::Config k;
    k.set_from_string(bad);
    EXPECT_THROW(frame::SecondarySettings::from_config(k), vp::ConfigError) << bad;
  }
}

// Occlusion agrees with Embree's; where only one is occluded, an occluder at an end of the
// range is a tie, anywhere else a disagreement by cause.
TEST(SecondaryRays, OcclusionAgreementCountsTiesAtTheRangesEnds) {
  frame::SecondaryRay r;
  r.t_lo = 1e-4f;
  r.t_hi = 2.0f;
  const scene::Hit none, mid{1.0f, 3u}, at_end{2.0f, 4u};
  frame::OcclusionAgreement a;
  a.compare(r, false, none, none);
  a.compare(r, true, mid, scene::Hit{1.0f, 5u});
  a.compare(r, true, at_end, none);
  a.compare(r, true, mid, none);
  a.compare(r, false, none, mid);
  EXPECT_EQ(a.rays(), 5u);
  EXPECT_EQ(a.agreed(), 3u);
  EXPECT_EQ(a.ties(), 1u);
  EXPECT_EQ(a.causes().at("occluded by ours only"), 1u);
  EXPECT_EQ(a.causes().at("occluded by Embree only"), 1u);
}

} // namespace

namespace {

// Every frame kernel function lands in its group by name prefix, the BVH's out-of-line
// traversal (bvh_traverse, bvh_occluded) in traversal.
TEST(FunctionGroups, ByNamePrefix) {
  for (const char* f : {"trav_kd", "trav_occluded_bvh", "kd_traverse", "kd_occluded",
                        "bvh_traverse", "bvh_occluded"})
    EXPECT_EQ(frame::function_group(f), "traversal") << f;
  for (const char* f : {"isect_wald", "wald_intersect"})
    EXPECT_EQ(frame::function_group(f), "intersection") << f;
  for (const char* f : {"grugsw_traverse", "grugsw_occluded", "grug_ray_exit"})
    EXPECT_EQ(frame::function_group(f), "grug_software") << f;
  for (const char* f : {"raygen", "write_results", "frame_secondary_pass"})
    EXPECT_EQ(frame::function_group(f), "other") << f;
}

} // namespace
