#pragma once

// The GrUG hash stage (paper section IV.B, Fig. 5), bit-accurate.
//
// One axis: a float32 x in [-1, 1] maps to the cell index floor((x + 1) / 2 * N), clamped to
// [0, N-1], for an N = 2^b grid (b = 7..9). The datapath works on the IEEE-754 bit pattern with
// integer subtraction, a barrel shifter, an OR tree and a 9-bit adder only -- no floating-point
// arithmetic -- exactly as the hardware does. It always computes the 9-bit index of the 512 grid;
// smaller grids drop the least significant bits (floor(floor(y * 512) / 2^k) = floor(y * 512 /
// 2^k), so dropping bits is exact). Three such pipelines run in parallel, one per axis, and their
// outputs are concatenated x-major into the cell id.

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

namespace grug {

/// Depth of the hash stage in cycles (paper Table I); one result per cycle per lane.
constexpr unsigned HASH_PIPELINE_DEPTH = 5;
/// Index bits per axis of the datapath (512 grid).
constexpr unsigned HASH_AXIS_BITS = 9;
/// The grids the unit runs: CONFIG.GRID_LOG2 in GRID_LOG2_MIN..GRID_LOG2_MAX (128, 256, 512
/// cells per axis). The scene compiler also builds the smaller powers of two down to
/// 2^COMPILER_GRID_LOG2_MIN (structure tests), which no platform command accepts.
constexpr unsigned GRID_LOG2_MIN = 7;
constexpr unsigned GRID_LOG2_MAX = 9;
constexpr unsigned COMPILER_GRID_LOG2_MIN = 1;

/// log2 of `cells` when the unit runs that grid, else std::nullopt.
constexpr std::optional<unsigned> unit_grid_log2(uint32_t cells) {
  for (unsigned b = GRID_LOG2_MIN; b <= GRID_LOG2_MAX; ++b)
    if (cells == 1u << b)
      return b;
  return std::nullopt;
}
/// The unit's grids, smallest first (128, 256, 512), and as text ("128, 256 or 512").
std::vector<uint32_t> unit_grids();
std::string unit_grids_text();

/// Error causes of one hash (bit mask); the unit ORs them into its sticky input-error flag.
enum HashError : uint32_t {
  HASH_OK = 0,
  HASH_ERR_RANGE = 1u << 0,    ///< finite input with |x| > 1
  HASH_ERR_NAN = 1u << 1,      ///< NaN (quiet or signalling)
  HASH_ERR_INFINITE = 1u << 2, ///< +inf or -inf
};

/// Human-readable list of the causes in `errors` ("none" when zero), for log lines.
std::string hash_error_names(uint32_t errors);

[[noreturn]] void throw_bad_grid_log2(unsigned log2);

/// Grid resolution per axis, N = 2^log2 with log2 in [GRID_LOG2_MIN, GRID_LOG2_MAX].
class GridSize {
public:
  /// Throws std::invalid_argument naming the value when log2 is outside 7..9.
  constexpr explicit GridSize(unsigned log2) : m_log2(log2) {
    if (log2 < GRID_LOG2_MIN || log2 > GRID_LOG2_MAX)
      throw_bad_grid_log2(log2);
  }
  constexpr unsigned log2() const { return m_log2; }
  constexpr uint32_t cells_per_axis() const { return 1u << m_log2; }
  constexpr uint32_t cell_count() const { return 1u << (3 * m_log2); }

private:
  unsigned m_log2;
};

/// Result of one axis: the cell index and the error causes (HashError bits).
struct AxisHash {
  uint32_t index;
  uint32_t errors;
};

/// Result for a point: the concatenated cell id and the OR of the three axes' error causes.
struct CellHash {
  uint32_t cell;
  uint32_t errors;
};

/// The float's IEEE-754 bit pattern.
inline uint32_t float_bits(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits;
}

/// 9-bit index floor((x + 1) / 2 * 512) of the 512 grid from x's bit pattern, clamped to
/// [0, 511]. Defined results outside [-1, 1]: x > 1 and +inf -> 511, x < -1 and -inf -> 0,
/// NaN -> 0, each with its HashError bit. -0.0 hashes like +0.0 (to 256).
constexpr AxisHash hash_axis_512(uint32_t bits) {
  // Stage 1 -- unpack and classify. A magnitude compare against the pattern of 1.0f
  // (0x3F800000) detects |x| > 1 including inf and NaN: IEEE-754 patterns of non-negative
  // floats order like unsigned integers.
  constexpr uint32_t ONE_BITS = 0x3F800000u;
  constexpr uint32_t HALF = 1u << (HASH_AXIS_BITS - 1); // 256: index of the cell starting at 0
  const uint32_t sign = bits >> 31;
  const uint32_t exponent = (bits >> 23) & 0xFFu;
  const uint32_t fraction = bits & 0x7FFFFFu;
  const uint32_t magnitude = bits & 0x7FFFFFFFu;
  const bool is_special = exponent == 0xFFu;
  const bool is_nan = is_special && fraction != 0;
  const bool is_infinite = is_special && fraction == 0;
  const bool out_of_range = magnitude > ONE_BITS;

  // Stage 2 -- shift amount by integer subtraction. |x| = sig * 2^(e - 150) with the 24-bit
  // significand sig = 1.f (hidden one for normal numbers, 0.f for denormals), so the half-axis
  // index |x| * 256 = sig * 2^(e - 142): the significand is shifted right by 142 - e. The
  // exponent alone selects the shift; e = 127 (|x| = 1) shifts by 15, e <= 118 (|x| < 1/256)
  // shifts everything out. Denormals (e = 0) always shift out; their true exponent 1 - 127
  // would too, so the hardware does not special-case them. Out-of-range exponents saturate
  // (their result is replaced in stage 5).
  constexpr uint32_t SHIFT_BASE = 127 + 23 - (HASH_AXIS_BITS - 1); // 142
  constexpr uint32_t SIGNIFICAND_BITS = 24;
  const uint32_t significand = (exponent != 0 ? 1u << 23 : 0u) | fraction;
  const uint32_t shift = exponent >= SHIFT_BASE ? 0 : SHIFT_BASE - exponent;

  // Stage 3 -- barrel shift and sticky OR tree. The shifter yields the truncated magnitude
  // index m = floor(|x| * 256) in 0..256; the OR of the bits shifted out (sticky) says whether
  // the truncation dropped anything, i.e. whether |x| * 256 is not an integer.
  //
  // Truncation correction, part 1 (the paper's +-0.5 .. +-0.503906 and +-0.25 cases): a
  // shifter fed with the stored 23 fraction bits alone returns 0 for |x| in
  // [0.5, 0.50390625) -- all fraction bits that survive the shift are zero there -- and
  // likewise just above 0.25, so those cells collide with cell 0 of the half axis. The hidden
  // one must land on index bit e - 119 (bit 7 for [0.5, 1), bit 6 for [0.25, 0.5), ...). Here it
  // is inserted ahead of the shifter (the 24-bit significand), which applies the correction to
  // every exponent at once and gives every cell a unique hash.
  uint32_t truncated = 0;
  uint32_t sticky = 0;
  if (shift >= SIGNIFICAND_BITS) {
    sticky = significand != 0 ? 1u : 0u;
  } else {
    truncated = significand >> shift;
    sticky = (significand & ((1u << shift) - 1u)) != 0 ? 1u : 0u;
  }

  // Stage 4 -- sign. floor(256 + x * 256) is 256 + m for x >= 0. For x < 0 it is
  // 256 - ceil(|x| * 256) = 256 - m - sticky: the truncation rounded the magnitude towards
  // zero, which for a negative x is upwards, so one more is borrowed whenever bits were lost
  // (truncation correction, part 2: without it every negative x that is not a cell boundary
  // lands one cell too high). One 9-bit subtractor with the sticky bit as borrow-in.
  // -0.0 gives m = 0, sticky = 0 -> 256, like +0.0.
  uint32_t index = sign != 0 ? HALF - truncated - sticky : HALF + truncated;

  // Stage 5 -- exceptions and clamp. x = +1.0 gives 512 and is clamped to the last cell (the
  // formula's clamp, not an error); inputs outside [-1, 1] saturate to the edge cell on their
  // side, NaN to cell 0.
  uint32_t errors = HASH_OK;
  if (is_nan) {
    index = 0;
    errors = HASH_ERR_NAN;
  } else if (out_of_range) {
    index = sign != 0 ? 0 : (1u << HASH_AXIS_BITS) - 1u;
    errors = is_infinite ? HASH_ERR_INFINITE : HASH_ERR_RANGE;
  } else if (index > (1u << HASH_AXIS_BITS) - 1u) {
    index = (1u << HASH_AXIS_BITS) - 1u;
  }
  return AxisHash{index, errors};
}

/// Index of one axis for `grid`: the 512-grid index with its least significant bits dropped.
constexpr AxisHash hash_axis(uint32_t bits, GridSize grid) {
  const AxisHash full = hash_axis_512(bits);
  return AxisHash{full.index >> (HASH_AXIS_BITS - grid.log2()), full.errors};
}

/// How the axis indices form the cell id (register CONFIG.CELL_ORDER, the same values).
enum class CellOrder : uint32_t {
  XMAJOR = 0, ///< ix << 2b | iy << b | iz: the indices concatenated (the paper's)
  MORTON = 1  ///< the bits interleaved: bit i of iz, iy, ix at 3i, 3i + 1, 3i + 2
};

/// Cell id from the three axis indices of a 2^b grid (b <= 10, any size the scene compiler
/// builds; the unit's are 7..9); the scene compiler fills the hash table in the same order.
/// Morton keeps the id below 2^3b as x-major does.
constexpr uint32_t cell_id_log2(uint32_t ix, uint32_t iy, uint32_t iz, unsigned b,
                                CellOrder order = CellOrder::XMAJOR) {
  const uint32_t mask = (1u << b) - 1u;
  ix &= mask;
  iy &= mask;
  iz &= mask;
  if (order == CellOrder::XMAJOR)
    return ix << (2 * b) | iy << b | iz;
  uint32_t id = 0;
  for (unsigned i = 0; i < b; ++i)
    id |= ((iz >> i) & 1u) << (3 * i) | ((iy >> i) & 1u) << (3 * i + 1) |
          ((ix >> i) & 1u) << (3 * i + 2);
  return id;
}

/// cell_id_log2 for the unit's grid.
constexpr uint32_t cell_id(uint32_t ix, uint32_t iy, uint32_t iz, GridSize grid,
                           CellOrder order = CellOrder::XMAJOR) {
  return cell_id_log2(ix, iy, iz, grid.log2(), order);
}

/// The three axis pipelines and the concatenation: the cell id of the point with bit patterns
/// (x, y, z).
constexpr CellHash hash_cell(uint32_t x_bits, uint32_t y_bits, uint32_t z_bits, GridSize grid,
                             CellOrder order = CellOrder::XMAJOR) {
  const AxisHash x = hash_axis(x_bits, grid);
  const AxisHash y = hash_axis(y_bits, grid);
  const AxisHash z = hash_axis(z_bits, grid);
  return CellHash{cell_id(x.index, y.index, z.index, grid, order), x.errors | y.errors | z.errors};
}

/// hash_cell of a point given as floats.
inline CellHash hash_point(float x, float y, float z, GridSize grid,
                           CellOrder order = CellOrder::XMAJOR) {
  return hash_cell(float_bits(x), float_bits(y), float_bits(z), grid, order);
}

} // namespace grug
