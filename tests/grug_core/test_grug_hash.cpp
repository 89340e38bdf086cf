// The GrUG hash stage against the exact reference: sampled (1M values and every neighbourhood
// that matters), and dedicated cases for +-0.5, +-0.25, +-1, -0.0, denormals, NaN, infinity.

#include "models/grug_core/grug_hash.h"
#include "tests/grug_core/hash_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace {

using grug::GridSize;
using grug_test::reference_cell;

constexpr unsigned GRID_LOG2S[] = {7, 8, 9};
constexpr uint32_t ONE_BITS = 0x3F800000u;
constexpr uint32_t SIGN = 0x80000000u;

float from_bits(uint32_t bits) {
  float x;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

/// Checks one bit pattern (|x| <= 1) in every grid; returns the number of mismatches.
int check_bits(uint32_t bits) {
  int failures = 0;
  for (unsigned log2 : GRID_LOG2S) {
    const GridSize grid(log2);
    const grug::AxisHash got = grug::hash_axis(bits, grid);
    const uint32_t want = reference_cell(bits, grid.cells_per_axis());
    if (got.index != want || got.errors != grug::HASH_OK) {
      if (++failures <= 5)
        ADD_FAILURE() << "bits 0x" << std::hex << bits << std::dec << " (" << from_bits(bits)
                      << ") grid " << grid.cells_per_axis() << ": hash " << got.index << " errors "
                      << got.errors << ", exact " << want;
    }
  }
  return failures;
}

/// Every pattern of both signs with magnitude pattern in [lo, hi] (inclusive).
int check_magnitude_range(uint32_t lo, uint32_t hi) {
  int failures = 0;
  for (uint32_t m = lo; m <= hi && failures < 10; ++m) {
    failures += check_bits(m);
    failures += check_bits(m | SIGN);
  }
  return failures;
}

/// Sampled values: uniform over the patterns of [-1, 1], plus +-64 ulps around every cell
/// boundary of the 512 grid (which contains the 256 and 128 boundaries), 0 and the ends.
std::vector<uint32_t> sampled_patterns() {
  std::vector<uint32_t> patterns;
  std::mt19937 rng(20261212);
  std::uniform_int_distribution<uint32_t> magnitude(0, ONE_BITS);
  for (int i = 0; i < 1000000; ++i)
    patterns.push_back(magnitude(rng) | ((rng() & 1u) ? SIGN : 0u));
  for (int k = 0; k <= 512; ++k) {
    // Boundary 2k/512 - 1 = (k - 256) / 256, exact in float.
    const float boundary = static_cast<float>(k - 256) / 256.0f;
    const uint32_t b = grug::float_bits(boundary);
    for (uint32_t d = 0; d <= 64; ++d) {
      // Walk the magnitude both ways from the boundary; clip to |x| <= 1.
      const uint32_t mag = b & ~SIGN;
      const uint32_t sign = b & SIGN;
      if (mag + d <= ONE_BITS)
        patterns.push_back(sign | (mag + d));
      if (mag >= d)
        patterns.push_back(sign | (mag - d));
    }
  }
  return patterns;
}

// The unit's grids, one contract for the unit, the scene compiler and every command.
TEST(GrugHash, UnitGridsAreTheGridLog2Range) {
  EXPECT_EQ(grug::unit_grids(), (std::vector<uint32_t>{128, 256, 512}));
  EXPECT_EQ(grug::unit_grids_text(), "128, 256 or 512");
  EXPECT_EQ(grug::unit_grid_log2(128), 7u);
  EXPECT_EQ(grug::unit_grid_log2(512), 9u);
  for (uint32_t cells : {0u, 1u, 64u, 100u, 1024u, 0x80000000u})
    EXPECT_FALSE(grug::unit_grid_log2(cells).has_value()) << cells;
  for (uint32_t cells : grug::unit_grids())
    EXPECT_EQ(GridSize(*grug::unit_grid_log2(cells)).cells_per_axis(), cells);
  EXPECT_THROW(GridSize(6), std::invalid_argument);
}

TEST(GrugHash, SampledValuesMatchExactFloor) {
  int failures = 0;
  for (uint32_t bits : sampled_patterns()) {
    failures += check_bits(bits);
    if (failures > 10)
      break;
  }
  EXPECT_EQ(failures, 0);
}

TEST(GrugHash, HalfNeighbourhoodIsExact) {
  // 0.49 .. 0.51 and -0.49 .. -0.51, every pattern: covers [0.5, 0.50390625), the range the
  // paper's truncation correction is for, and the cells on both sides.
  EXPECT_EQ(check_magnitude_range(grug::float_bits(0.49f), grug::float_bits(0.51f)), 0);
  const GridSize g512(9);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(0.5f), g512).index, 384u);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(0.50390625f), g512).index, 385u);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(std::nextafter(0.50390625f, 0.0f)), g512).index, 384u);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(std::nextafter(0.5f, 0.0f)), g512).index, 383u);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(-0.5f), g512).index, 128u);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(std::nextafter(-0.5f, -1.0f)), g512).index, 127u);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(-0.50390625f), g512).index, 127u);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(std::nextafter(-0.50390625f, -1.0f)), g512).index,
            126u);
}

TEST(GrugHash, QuarterNeighbourhoodIsExact) {
  EXPECT_EQ(check_magnitude_range(grug::float_bits(0.245f), grug::float_bits(0.255f)), 0);
  const GridSize g512(9);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(0.25f), g512).index, 320u);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(std::nextafter(0.25f, 0.0f)), g512).index, 319u);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(-0.25f), g512).index, 192u);
  EXPECT_EQ(grug::hash_axis(grug::float_bits(std::nextafter(-0.25f, -1.0f)), g512).index, 191u);
}

TEST(GrugHash, EveryCellHasItsOwnLowerBoundary) {
  // The hash is monotonic (checked by the sampled and exhaustive tests); here every cell k's
  // lower boundary 2k/N - 1 hashes to k and the float just below it to k - 1, so no two cells
  // share a hash and none is skipped.
  for (unsigned log2 : GRID_LOG2S) {
    const GridSize grid(log2);
    const int n = static_cast<int>(grid.cells_per_axis());
    for (int k = 1; k < n; ++k) {
      const float boundary = static_cast<float>(2 * k - n) / static_cast<float>(n);
      const float below = std::nextafter(boundary, -2.0f);
      EXPECT_EQ(grug::hash_axis(grug::float_bits(boundary), grid).index, uint32_t(k))
          << "grid " << n << " boundary " << boundary;
      EXPECT_EQ(grug::hash_axis(grug::float_bits(below), grid).index, uint32_t(k - 1))
          << "grid " << n << " below " << below;
    }
  }
}

TEST(GrugHash, EndsClampWithoutError) {
  for (unsigned log2 : GRID_LOG2S) {
    const GridSize grid(log2);
    const uint32_t last = grid.cells_per_axis() - 1;
    const grug::AxisHash plus_one = grug::hash_axis(ONE_BITS, grid);
    EXPECT_EQ(plus_one.index, last);
    EXPECT_EQ(plus_one.errors, grug::HASH_OK);
    EXPECT_EQ(grug::hash_axis(ONE_BITS - 1, grid).index, last);
    const grug::AxisHash minus_one = grug::hash_axis(ONE_BITS | SIGN, grid);
    EXPECT_EQ(minus_one.index, 0u);
    EXPECT_EQ(minus_one.errors, grug::HASH_OK);
    EXPECT_EQ(grug::hash_axis((ONE_BITS - 1) | SIGN, grid).index, 0u);
  }
}

TEST(GrugHash, OutsideUnitRangeSaturatesWithError) {
  const GridSize grid(8);
  for (float x : {1.0000001f, 1.5f, 2.0f, 1e30f, std::numeric_limits<float>::max()}) {
    const grug::AxisHash up = grug::hash_axis(grug::float_bits(x), grid);
    EXPECT_EQ(up.index, 255u) << x;
    EXPECT_EQ(up.errors, grug::HASH_ERR_RANGE) << x;
    const grug::AxisHash down = grug::hash_axis(grug::float_bits(-x), grid);
    EXPECT_EQ(down.index, 0u) << -x;
    EXPECT_EQ(down.errors, grug::HASH_ERR_RANGE) << -x;
  }
}

TEST(GrugHash, NegativeZeroHashesLikePositiveZero) {
  for (unsigned log2 : GRID_LOG2S) {
    const GridSize grid(log2);
    const grug::AxisHash pos = grug::hash_axis(0u, grid);
    const grug::AxisHash neg = grug::hash_axis(SIGN, grid);
    EXPECT_EQ(pos.index, grid.cells_per_axis() / 2);
    EXPECT_EQ(neg.index, pos.index);
    EXPECT_EQ(neg.errors, grug::HASH_OK);
  }
}

TEST(GrugHash, DenormalsFallBesideTheCentre) {
  // Positive denormals are in the cell starting at 0, negative ones in the cell ending at 0.
  const uint32_t denormals[] = {1u, 2u, 3u, 0x12345u, 0x400000u, 0x7FFFFEu, 0x7FFFFFu};
  for (unsigned log2 : GRID_LOG2S) {
    const GridSize grid(log2);
    const uint32_t centre = grid.cells_per_axis() / 2;
    for (uint32_t d : denormals) {
      EXPECT_EQ(grug::hash_axis(d, grid).index, centre) << d;
      EXPECT_EQ(grug::hash_axis(d | SIGN, grid).index, centre - 1) << d;
      EXPECT_EQ(grug::hash_axis(d | SIGN, grid).errors, grug::HASH_OK);
      EXPECT_EQ(check_bits(d) + check_bits(d | SIGN), 0);
    }
  }
  // Smallest normal, too.
  EXPECT_EQ(check_bits(0x00800000u) + check_bits(0x80800000u), 0);
}

TEST(GrugHash, NanGivesCellZeroAndNanError) {
  const uint32_t nans[] = {0x7FC00000u, 0x7F800001u, 0x7FFFFFFFu, 0xFFC00000u, 0xFF800001u};
  for (unsigned log2 : GRID_LOG2S) {
    for (uint32_t n : nans) {
      const grug::AxisHash h = grug::hash_axis(n, GridSize(log2));
      EXPECT_EQ(h.index, 0u) << std::hex << n;
      EXPECT_EQ(h.errors, grug::HASH_ERR_NAN) << std::hex << n;
    }
  }
}

TEST(GrugHash, InfinitySaturatesWithInfiniteError) {
  const GridSize grid(9);
  const grug::AxisHash pos = grug::hash_axis(0x7F800000u, grid);
  EXPECT_EQ(pos.index, 511u);
  EXPECT_EQ(pos.errors, grug::HASH_ERR_INFINITE);
  const grug::AxisHash neg = grug::hash_axis(0xFF800000u, grid);
  EXPECT_EQ(neg.index, 0u);
  EXPECT_EQ(neg.errors, grug::HASH_ERR_INFINITE);
}

TEST(GrugHash, SmallerGridsDropLeastSignificantBits) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<uint32_t> magnitude(0, ONE_BITS);
  for (int i = 0; i < 10000; ++i) {
    const uint32_t bits = magnitude(rng) | ((rng() & 1u) ? SIGN : 0u);
    const uint32_t i512 = grug::hash_axis_512(bits).index;
    EXPECT_EQ(grug::hash_axis(bits, GridSize(8)).index, i512 >> 1);
    EXPECT_EQ(grug::hash_axis(bits, GridSize(7)).index, i512 >> 2);
  }
}

TEST(GrugHash, CellIdConcatenatesXMajor) {
  const GridSize g128(7);
  EXPECT_EQ(grug::cell_id(1, 2, 3, g128), (1u << 14) | (2u << 7) | 3u);
  EXPECT_EQ(grug::cell_id(127, 127, 127, g128), g128.cell_count() - 1);
  const GridSize g512(9);
  EXPECT_EQ(grug::cell_id(511, 0, 0, g512), 511u << 18);
  EXPECT_EQ(grug::cell_id(0, 511, 0, g512), 511u << 9);
  EXPECT_EQ(grug::cell_id(0, 0, 511, g512), 511u);
  EXPECT_EQ(g512.cell_count(), 512u * 512u * 512u);

  // A point's cell: x = -1 (cell 0), y = 0 (centre), z = 1 (last), and errors OR together.
  const grug::CellHash c = grug::hash_point(-1.0f, 0.0f, 1.0f, g128);
  EXPECT_EQ(c.cell, grug::cell_id(0, 64, 127, g128));
  EXPECT_EQ(c.errors, grug::HASH_OK);
  const grug::CellHash e = grug::hash_point(std::nanf(""), 3.0f, -INFINITY, g128);
  EXPECT_EQ(e.cell, grug::cell_id(0, 127, 0, g128));
  EXPECT_EQ(e.errors, grug::HASH_ERR_NAN | grug::HASH_ERR_RANGE | grug::HASH_ERR_INFINITE);

  // Each axis lands in its own field: (x, y, z) = (0.5, -0.5, 0.25) in the 512 grid.
  EXPECT_EQ(grug::hash_point(0.5f, -0.5f, 0.25f, g512).cell, grug::cell_id(384, 128, 320, g512));
}

// The datapath is constexpr: the fixed function is also checked at compile time.
static_assert(grug::hash_axis_512(0x3F000000u).index == 384, "0.5 -> 384");
static_assert(grug::hash_axis_512(0xBF000001u).index == 127, "-0.50000006 -> 127");
static_assert(grug::hash_cell(0, 0, 0, GridSize(9)).cell == (256u << 18 | 256u << 9 | 256u),
              "origin -> centre cell");

TEST(GrugHash, GridSizeRejectsOutOfRangeLog2) {
  EXPECT_THROW(GridSize(6), std::invalid_argument);
  EXPECT_THROW(GridSize(10), std::invalid_argument);
  try {
    GridSize bad(12);
    FAIL() << "no exception for log2 12 (" << bad.log2() << ")";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("12"), std::string::npos) << e.what();
  }
  EXPECT_EQ(GridSize(9).cells_per_axis(), 512u);
}

TEST(GrugHash, ErrorNames) {
  EXPECT_EQ(grug::hash_error_names(grug::HASH_OK), "none");
  EXPECT_EQ(grug::hash_error_names(grug::HASH_ERR_NAN | grug::HASH_ERR_RANGE), "out-of-range|nan");
  EXPECT_EQ(grug::hash_error_names(grug::HASH_ERR_INFINITE), "infinite");
}

} // namespace

TEST(GrugHash, MortonCellIdInterleavesTheAxisBitsAndIsABijection) {
  const grug::GridSize grid(7);
  // Bit i of iz, iy, ix at 3i, 3i + 1, 3i + 2.
  EXPECT_EQ(grug::cell_id(1, 0, 0, grid, grug::CellOrder::MORTON), 4u);
  EXPECT_EQ(grug::cell_id(0, 1, 0, grid, grug::CellOrder::MORTON), 2u);
  EXPECT_EQ(grug::cell_id(0, 0, 1, grid, grug::CellOrder::MORTON), 1u);
  EXPECT_EQ(grug::cell_id(127, 127, 127, grid, grug::CellOrder::MORTON), (1u << 21) - 1u);
  EXPECT_EQ(grug::cell_id(0b1010, 0b0110, 0b0011, grid, grug::CellOrder::MORTON),
            0b100'010'111'001u);
  // Every cell gets its own id below 2^21, as x-major does; a 2x2x2 block of cells with even
  // corner fills 8 consecutive ids (one 16-byte run of 2-byte entries).
  std::vector<uint8_t> seen(1u << 21, 0);
  for (uint32_t x = 0; x < 128; ++x)
    for (uint32_t y = 0; y < 128; ++y)
      for (uint32_t z = 0; z < 128; ++z) {
        const uint32_t id = grug::cell_id(x, y, z, grid, grug::CellOrder::MORTON);
        ASSERT_LT(id, 1u << 21);
        ASSERT_EQ(seen[id]++, 0) << x << "," << y << "," << z;
        if (x % 2 == 0 && y % 2 == 0 && z % 2 == 0) {
          ASSERT_EQ(grug::cell_id(x + 1, y + 1, z + 1, grid, grug::CellOrder::MORTON), id + 7u);
        }
      }
  EXPECT_EQ(grug::cell_id(3, 2, 1, grid), 3u << 14 | 2u << 7 | 1u); // default: x-major
}
