// The projection stage (fused o + t * d) and the firmware's traversal arithmetic from
// firmware/include/grug_traverse.h, checked against the model's projection and hash.

#include "models/grug_core/grug_hash.h"
#include "models/grug_core/grug_projection.h"

#include "firmware/include/grug_insn.h"
#include "firmware/include/grug_traverse.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

namespace {

TEST(GrugProjection, IsFusedWithOneRounding) {
  // d * t = 1 + 2^-11 + 2^-24 exactly. Unfused, the product rounds (a tie, to even) to
  // 1 + 2^-11 and o + d * t gives 2^-11; fused keeps the 2^-24.
  const float d = 1.0f + std::ldexp(1.0f, -12);
  const float fused = std::ldexp(1.0f, -11) + std::ldexp(1.0f, -24);
  volatile float product = d * d; // forced float rounding
  EXPECT_EQ(-1.0f + product, std::ldexp(1.0f, -11));
  EXPECT_EQ(grug::project_axis(-1.0f, d, d), fused);
  EXPECT_EQ(grug_project(-1.0f, d, d), fused);
}

TEST(GrugProjection, ZeroTminLeavesOrigin) {
  const std::array<float, 3> o{0.25f, -0.75f, 1.0f};
  const std::array<float, 3> d{-0.3f, 0.9f, 0.1f};
  EXPECT_EQ(grug::project(o, d, 0.0f), o);
  EXPECT_EQ(grug::PROJECTION_PIPELINE_DEPTH, 2u);
}

TEST(GrugProjection, ThreeAxesAreIndependent) {
  const std::array<float, 3> o{0.0f, 0.5f, -0.5f};
  const std::array<float, 3> d{1.0f, -1.0f, 0.5f};
  const std::array<float, 3> want{0.25f, 0.25f, -0.375f};
  EXPECT_EQ(grug::project(o, d, 0.25f), want);
}

TEST(GrugProjection, FirmwareHelperIsBitIdenticalToModel) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_real_distribution<float> t_range(0.0f, 4.0f);
  for (int i = 0; i < 100000; ++i) {
    const float o = unit(rng);
    const float d = unit(rng);
    const float t = t_range(rng);
    const float a = grug::project_axis(o, d, t);
    const float b = grug_project(o, d, t);
    ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0) << o << " + " << t << " * " << d;
  }
}

/// Whether the unit would hash p into the box of cells [lo_cell, hi_cell) per axis.
bool unit_hashes_into(const float p[3], const uint32_t lo_cell[3], const uint32_t hi_cell[3],
                      grug::GridSize grid) {
  for (int a = 0; a < 3; ++a) {
    const uint32_t c = grug::hash_axis(grug::float_bits(p[a]), grid).index;
    if (c < lo_cell[a] || c >= hi_cell[a])
      return false;
  }
  return true;
}

float next_up(float t) {
  return std::nextafter(t, INFINITY);
}

float next_down(float t) {
  return std::nextafter(t, 0.0f);
}

TEST(GrugTraverse, FirstCrossingIsExactAndIndependentOfTheEstimate) {
  // The smallest t >= 0 at which the unit's projection has crossed the face: crossed there, not
  // at the float below, whatever the search starts from.
  std::mt19937 rng(4243);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_int_distribution<int> plane(0, 256);
  int off_slab = 0;
  for (int i = 0; i < 20000; ++i) {
    const float o = i % 4 == 0 ? unit(rng) * 5.0f : unit(rng);
    float d = unit(rng);
    if (i % 8 == 1)
      d *= 1e-6f; // nearly parallel: many ulps of t per ulp of p
    if (d == 0.0f)
      continue;
    const float face = static_cast<float>(plane(rng)) / 128.0f - 1.0f;
    const float slab = (face - o) * (1.0f / d);
    const float t = grug_first_crossing(o, d, face, slab);
    const auto crossed = [&](float x) {
      return grug_crossed(o, d, face, grug::float_bits(x)) != 0;
    };
    ASSERT_TRUE(crossed(t)) << o << " " << d << " " << face;
    if (t > 0.0f) {
      ASSERT_FALSE(crossed(next_down(t))) << o << " " << d << " " << face;
    }
    for (float start : {0.0f, slab * 2.0f, next_up(slab), -slab, INFINITY, NAN})
      ASSERT_EQ(grug_first_crossing(o, d, face, start), t) << "start " << start;
    off_slab += slab > 0.0f && t != slab;
  }
  EXPECT_GT(off_slab, 0) << "rounding should make the slab value miss sometimes";
}

TEST(GrugTraverse, GroupExitIsTheFirstPointTheUnitHashesOutsideTheBox) {
  // Random cell-aligned boxes and rays starting inside them: at tmax the unit's hash lies
  // outside the box, at the float below tmax still inside it (no cell is skipped).
  const grug::GridSize grid(8);
  const float cell = 2.0f / static_cast<float>(grid.cells_per_axis());
  std::mt19937 rng(4242);
  std::uniform_int_distribution<uint32_t> corner(0, grid.cells_per_axis() - 1);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_real_distribution<float> frac(0.0f, 1.0f);
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    uint32_t lo_cell[3];
    uint32_t hi_cell[3];
    GrugGroup g{};
    float o[3];
    float d[3];
    for (int a = 0; a < 3; ++a) {
      const uint32_t c0 = corner(rng);
      const uint32_t c1 = corner(rng);
      lo_cell[a] = std::min(c0, c1);
      hi_cell[a] = std::max(c0, c1) + 1;
      g.lo[a] = static_cast<float>(lo_cell[a]) * cell - 1.0f; // exact: multiples of 2^-7
      g.hi[a] = static_cast<float>(hi_cell[a]) * cell - 1.0f;
      // Origins on a face, edge or corner of the box, or inside it; some zero directions.
      o[a] = i % 3 == a ? g.lo[a] : g.lo[a] + frac(rng) * (g.hi[a] - g.lo[a]);
      if (!(o[a] < g.hi[a]))
        o[a] = g.lo[a];
      d[a] = i % 5 == a ? (i % 2 ? 0.0f : -0.0f) : unit(rng);
    }
    if (!unit_hashes_into(o, lo_cell, hi_cell, grid))
      continue;
    float inv_d[3];
    grug_inverse(d, inv_d);
    const float t = grug_group_tmax(o, d, inv_d, &g, 0.0f);
    ASSERT_GT(t, 0.0f);
    ASSERT_TRUE(std::isfinite(t));
    const float p[3] = {grug_project(o[0], d[0], t), grug_project(o[1], d[1], t),
                        grug_project(o[2], d[2], t)};
    const float q[3] = {grug_project(o[0], d[0], next_down(t)),
                        grug_project(o[1], d[1], next_down(t)),
                        grug_project(o[2], d[2], next_down(t))};
    EXPECT_TRUE(unit_hashes_into(q, lo_cell, hi_cell, grid)) << "ray " << i;
    ++checked;
    // On or beyond the scene's +1 face the hash clamps into the edge cell; the box test
    // (p < hi) still says outside, and the kernel's loop has reached tabsmax there.
    if (std::fabs(p[0]) >= 1.0f || std::fabs(p[1]) >= 1.0f || std::fabs(p[2]) >= 1.0f)
      continue;
    EXPECT_FALSE(unit_hashes_into(p, lo_cell, hi_cell, grid)) << "ray " << i << " exit " << t;
  }
  EXPECT_GT(checked, 10000);
}

TEST(GrugTraverse, ClipAndZeroDirections) {
  const float lo[3] = {-1.0f, -1.0f, -1.0f};
  const float hi[3] = {1.0f, 1.0f, 1.0f};
  const float o[3] = {0.0f, 0.0f, 0.0f};
  const float zero[3] = {0.0f, -0.0f, 0.0f};
  float inv_d[3];
  float t0 = -1.0f;
  float t1 = -1.0f;
  grug_inverse(zero, inv_d);
  ASSERT_TRUE(grug_clip(o, zero, inv_d, lo, hi, &t0, &t1));
  EXPECT_EQ(t0, 0.0f);
  EXPECT_TRUE(std::isinf(t1));
  GrugGroup g{{-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, 1.0f}, 0, 0};
  EXPECT_TRUE(std::isinf(grug_group_tmax(o, zero, inv_d, &g, 0.0f)));
  // Leaving through -1: the box is half-open, the exit is the first t with p < -1.
  const float d[3] = {-1.0f, 0.0f, -0.0f};
  grug_inverse(d, inv_d);
  ASSERT_TRUE(grug_clip(o, d, inv_d, lo, hi, &t0, &t1));
  EXPECT_EQ(t0, 0.0f);
  EXPECT_EQ(t1, next_up(1.0f));
  // Leaving through +1: p = 1 is already outside.
  const float e[3] = {1.0f, 0.0f, 0.0f};
  grug_inverse(e, inv_d);
  ASSERT_TRUE(grug_clip(o, e, inv_d, lo, hi, &t0, &t1));
  EXPECT_EQ(t1, 1.0f);
  // An origin on the +1 face with d = 0 on that axis is outside; on -1 inside.
  const float on_hi[3] = {1.0f, 0.0f, 0.0f};
  const float along_y[3] = {0.0f, 1.0f, 0.0f};
  grug_inverse(along_y, inv_d);
  EXPECT_FALSE(grug_clip(on_hi, along_y, inv_d, lo, hi, &t0, &t1));
  const float on_lo[3] = {-1.0f, 0.0f, 0.0f};
  EXPECT_TRUE(grug_clip(on_lo, along_y, inv_d, lo, hi, &t0, &t1));
  // Entering from outside: the first t with p >= -1.
  const float far[3] = {-3.0f, 0.5f, 0.5f};
  grug_inverse(e, inv_d);
  ASSERT_TRUE(grug_clip(far, e, inv_d, lo, hi, &t0, &t1));
  EXPECT_EQ(t0, 2.0f);
  EXPECT_EQ(t1, 4.0f);
  // A tmin the group's box does not hold (inconsistent data) is still exceeded.
  EXPECT_EQ(grug_group_tmax(o, e, inv_d, &g, 3.0f), next_up(3.0f));
}

/// grug_clip by definition: every axis's near and far crossing searched exactly.
bool clip_every_axis(const float o[3], const float d[3], const float inv_d[3], const float lo[3],
                     const float hi[3], float& t0, float& t1) {
  t0 = 0.0f;
  t1 = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0f) {
      if (!(lo[a] <= o[a] && o[a] < hi[a]))
        return false;
      continue;
    }
    const float near_face = d[a] > 0.0f ? lo[a] : hi[a];
    const float far_face = d[a] > 0.0f ? hi[a] : lo[a];
    t0 = std::max(t0, grug_first_crossing(o[a], d[a], near_face, (near_face - o[a]) * inv_d[a]));
    t1 = std::min(t1, grug_first_crossing(o[a], d[a], far_face, (far_face - o[a]) * inv_d[a]));
  }
  return t0 < t1;
}

/// grug_group_tmax by definition: the smallest exact far-face crossing over every axis.
float tmax_every_axis(const float o[3], const float d[3], const float inv_d[3], const GrugGroup& g,
                      float tmin) {
  float t = std::numeric_limits<float>::infinity();
  for (int a = 0; a < 3; ++a)
    if (d[a] != 0.0f) {
      const float face = d[a] > 0.0f ? g.hi[a] : g.lo[a];
      t = std::min(t, grug_first_crossing(o[a], d[a], face, (face - o[a]) * inv_d[a]));
    }
  if (!(t > tmin))
    t = std::nextafter(std::fabs(tmin), std::numeric_limits<float>::infinity());
  return t;
}

struct RandomRay {
  float o[3], d[3], inv_d[3];
};

/// Rays from [-3, 3)^3, now and then with an origin on a whole number (a face) or an
/// axis-parallel direction.
RandomRay random_ray(std::mt19937& rng) {
  std::uniform_real_distribution<float> pos(-3.0f, 3.0f);
  std::uniform_real_distribution<float> dir(-1.0f, 1.0f);
  std::uniform_int_distribution<int> pick(0, 9);
  RandomRay r;
  for (int k = 0; k < 3; ++k) {
    r.o[k] = pick(rng) == 0 ? std::round(pos(rng)) : pos(rng);
    r.d[k] = pick(rng) == 0 ? 0.0f : dir(rng);
  }
  grug_inverse(r.d, r.inv_d);
  return r;
}

TEST(GrugTraverse, ClipSearchingOneAxisEqualsSearchingEveryAxis) {
  std::mt19937 rng(7);
  const float lo[3] = {-1.0f, -1.0f, -1.0f};
  const float hi[3] = {1.0f, 1.0f, 1.0f};
  int inside = 0;
  for (int i = 0; i < 200000; ++i) {
    const RandomRay r = random_ray(rng);
    float a0 = -1, a1 = -1, b0 = -1, b1 = -1;
    const bool a = grug_clip(r.o, r.d, r.inv_d, lo, hi, &a0, &a1) != 0;
    const bool b = clip_every_axis(r.o, r.d, r.inv_d, lo, hi, b0, b1);
    ASSERT_EQ(a, b) << "ray " << i;
    if (a) {
      ++inside;
      ASSERT_EQ(std::memcmp(&a0, &b0, 4), 0) << "ray " << i << " enter " << a0 << " vs " << b0;
      ASSERT_EQ(std::memcmp(&a1, &b1, 4), 0) << "ray " << i << " exit " << a1 << " vs " << b1;
    }
  }
  EXPECT_GT(inside, 20000);
}

TEST(GrugTraverse, GroupTmaxSearchingOneAxisEqualsSearchingEveryAxis) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> cell(0, 127);
  std::uniform_int_distribution<int> extent(1, 16);
  for (int i = 0; i < 200000; ++i) {
    const RandomRay r = random_ray(rng);
    GrugGroup g{};
    for (int k = 0; k < 3; ++k) { // a cell-aligned box of the 128 grid
      const int c = cell(rng);
      g.lo[k] = -1.0f + static_cast<float>(c) / 64.0f;
      g.hi[k] = std::min(1.0f, g.lo[k] + static_cast<float>(extent(rng)) / 64.0f);
    }
    float tmin = 0.0f, t_exit = 0.0f; // a tmin inside the box when the ray meets it, else 0
    if (!grug_clip(r.o, r.d, r.inv_d, g.lo, g.hi, &tmin, &t_exit))
      tmin = 0.0f;
    const float a = grug_group_tmax(r.o, r.d, r.inv_d, &g, tmin);
    const float b = tmax_every_axis(r.o, r.d, r.inv_d, g, tmin);
    ASSERT_EQ(std::memcmp(&a, &b, 4), 0) << "ray " << i << ": " << a << " vs " << b;
  }
}

} // namespace
