// The projection stage (fused o + t * d) and the firmware's consistency helpers from
// firmware/include/grug_insn.h, checked against the model's projection and hash.

#include "models/grug/grug_hash.h"
#include "models/grug/grug_projection.h"

#include "firmware/include/grug_insn.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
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

TEST(GrugProjection, BoxExitAlwaysLeavesTheGroupForTheUnit) {
  // Random cell-aligned boxes and rays starting inside them: the unit's hash of the point
  // projected at the exit lies outside the box, and that point is next to the exact exit point.
  const grug::GridSize grid(8);
  const float cell = 2.0f / static_cast<float>(grid.cells_per_axis());
  std::mt19937 rng(4242);
  std::uniform_int_distribution<uint32_t> corner(0, grid.cells_per_axis() - 1);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_real_distribution<float> frac(0.0f, 1.0f);
  int nudged = 0;
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    uint32_t lo_cell[3];
    uint32_t hi_cell[3];
    float lo[3];
    float hi[3];
    float o[3];
    float d[3];
    for (int a = 0; a < 3; ++a) {
      const uint32_t c0 = corner(rng);
      const uint32_t c1 = corner(rng);
      lo_cell[a] = std::min(c0, c1);
      hi_cell[a] = std::max(c0, c1) + 1;
      lo[a] = static_cast<float>(lo_cell[a]) * cell - 1.0f; // exact: multiples of 2^-7
      hi[a] = static_cast<float>(hi_cell[a]) * cell - 1.0f;
      o[a] = lo[a] + frac(rng) * (hi[a] - lo[a]);
      if (!(o[a] < hi[a]))
        o[a] = lo[a];
      d[a] = unit(rng);
    }
    if (!unit_hashes_into(o, lo_cell, hi_cell, grid))
      continue;
    const float t = grug_box_exit(o, d, lo, hi, 0.0f);
    ASSERT_TRUE(std::isfinite(t));
    ASSERT_GT(t, 0.0f);
    const float p[3] = {grug_project(o[0], d[0], t), grug_project(o[1], d[1], t),
                        grug_project(o[2], d[2], t)};
    // A point on or beyond the scene's faces is clamped by the hash into an edge cell: the ray
    // has left the scene (t >= tabsmax) and the kernel stops before asking the unit; skip.
    if (std::fabs(p[0]) >= 1.0f || std::fabs(p[1]) >= 1.0f || std::fabs(p[2]) >= 1.0f)
      continue;
    ++checked;
    EXPECT_FALSE(unit_hashes_into(p, lo_cell, hi_cell, grid))
        << "ray " << i << " exit " << t << " still hashes into its box";
    // No cell is skipped: on the exit axis the point is within a few ulps past the face (the
    // doubling nudge overshoots at most twice what is needed), and every axis's cell is in the
    // box or next to it.
    int exit_axis = -1;
    double exact = INFINITY;
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0.0f)
        continue;
      const double ta = ((d[a] > 0 ? hi[a] : lo[a]) - double{o[a]}) / d[a];
      if (ta < exact) {
        exact = ta;
        exit_axis = a;
      }
    }
    ASSERT_GE(exit_axis, 0);
    const float face = d[exit_axis] > 0 ? hi[exit_axis] : lo[exit_axis];
    EXPECT_NEAR(p[exit_axis], face, 1e-6) << "ray " << i;
    for (int a = 0; a < 3; ++a) {
      const uint32_t c = grug::hash_axis(grug::float_bits(p[a]), grid).index;
      EXPECT_TRUE(c + 1 >= lo_cell[a] && c <= hi_cell[a]) << "ray " << i << " axis " << a;
    }
    nudged += t != static_cast<float>(exact);
  }
  // Rounding does make some exits need the nudge; the test exercises it.
  EXPECT_GT(nudged, 0);
  EXPECT_GT(checked, 10000);
}

TEST(GrugProjection, BoxExitExceedsTminAndHandlesZeroDirection) {
  const float lo[3] = {-1.0f, -1.0f, -1.0f};
  const float hi[3] = {1.0f, 1.0f, 1.0f};
  const float o[3] = {0.0f, 0.0f, 0.0f};
  const float zero[3] = {0.0f, 0.0f, 0.0f};
  EXPECT_TRUE(std::isinf(grug_box_exit(o, zero, lo, hi, 0.0f)));
  const float d[3] = {-1.0f, 0.0f, 0.0f};
  // Exit through -1: the point must be strictly below -1 for the unit to leave the box.
  const float t = grug_box_exit(o, d, lo, hi, 0.0f);
  EXPECT_LT(grug_project(0.0f, -1.0f, t), -1.0f);
  // A tmin already beyond the slab exit is still exceeded.
  EXPECT_GT(grug_box_exit(o, d, lo, hi, 3.0f), 3.0f);
}

TEST(GrugProjection, AddUlps) {
  EXPECT_EQ(grug_add_ulps(1.0f, 1), std::nextafter(1.0f, 2.0f));
  EXPECT_EQ(grug_add_ulps(-0.0f, 1), std::nextafter(0.0f, 1.0f));
  EXPECT_TRUE(std::isinf(grug_add_ulps(std::numeric_limits<float>::max(), 4)));
}

} // namespace
