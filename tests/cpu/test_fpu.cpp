/// F-extension helpers: software rounding (RMM path), the software-rounded integer
/// conversions, fcvt.w[u].s, and the isolation of the guest's fflags from the simulator's own
/// float math.

#include "models/cpu/exec.h"
#include "models/cpu/fpu.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace cpu::fp;

TEST(RoundToSingle, ModesOnATie) {
  const double tie = 1.0 + std::ldexp(1.0, -24); // exactly between 1 and 1 + 2^-23
  uint32_t fl = 0;
  EXPECT_EQ(round_to_single(tie, false, RNE, fl), 0x3f800000u);
  EXPECT_EQ(round_to_single(tie, false, RMM, fl), 0x3f800001u);
  EXPECT_EQ(round_to_single(tie, false, RTZ, fl), 0x3f800000u);
  EXPECT_EQ(round_to_single(tie, false, RUP, fl), 0x3f800001u);
  EXPECT_EQ(round_to_single(-tie, false, RDN, fl), 0xbf800001u);
  EXPECT_EQ(fl, NX);
  // A sticky bit turns the tie into "above half".
  fl = 0;
  EXPECT_EQ(round_to_single(tie, true, RNE, fl), 0x3f800001u);
  // Exact: no flags.
  fl = 0;
  EXPECT_EQ(round_to_single(1.5, false, RMM, fl), 0x3fc00000u);
  EXPECT_EQ(fl, 0u);
}

TEST(RoundToSingle, OverflowUnderflowAndTininessAfterRounding) {
  uint32_t fl = 0;
  EXPECT_EQ(round_to_single(std::ldexp(1.0, 128), false, RMM, fl), 0x7f800000u);
  EXPECT_EQ(fl, OF | NX);
  fl = 0;
  EXPECT_EQ(round_to_single(std::ldexp(1.0, 128), false, RTZ, fl), 0x7f7fffffu);
  fl = 0;
  // (2^25 - 1) * 2^-151 rounds to 2^-126 with unbounded exponent: not tiny.
  EXPECT_EQ(round_to_single(std::ldexp(33554431.0, -151), false, RMM, fl), 0x00800000u);
  EXPECT_EQ(fl, NX);
  fl = 0;
  EXPECT_EQ(round_to_single(std::ldexp(33554431.0, -151), false, RTZ, fl), 0x007fffffu);
  EXPECT_EQ(fl, UF | NX);
  fl = 0;
  EXPECT_EQ(round_to_single(std::ldexp(1.0, -149), false, RMM, fl), 0x00000001u);
  EXPECT_EQ(fl, 0u); // exact subnormal: no underflow
  fl = 0;
  EXPECT_EQ(round_to_single(std::ldexp(1.0, -151), false, RMM, fl), 0u);
  EXPECT_EQ(fl, UF | NX);
  fl = 0;
  EXPECT_EQ(round_to_single(std::ldexp(1.0, -150), false, RMM, fl), 1u); // tie, away
}

// fcvt.s.w[u] in RMM and the other software-rounded modes: the operand is an integer, even
// when its bits are a signalling NaN's (the differential vectors found NV raised for it).
TEST(ArithRounded, IntegerConversionsOfNanPatternedIntegers) {
  for (unsigned rm : {RTZ, RDN, RUP, RMM}) {
    uint32_t fl = 0;
    // -5099211 (0xffb23135) is -5099211.0 exactly in RMM and RTZ alike: 24 bits.
    EXPECT_EQ(arith_rounded(Arith::CVT_S_W, 0xffb23135u, 0, 0, rm, fl), 0xca9b9d96u) << rm;
    EXPECT_EQ(fl, 0u) << rm;
    fl = 0;
    // 0xff90c9b4 as unsigned is 4287678900: rounded to 24 bits, inexact.
    const uint32_t r = arith_rounded(Arith::CVT_S_WU, 0xff90c9b4u, 0, 0, rm, fl);
    EXPECT_EQ(r & 0xffffff00u, 0x4f7f9000u) << rm;
    EXPECT_EQ(fl, NX) << rm;
  }
  uint32_t fl = 0;
  EXPECT_EQ(arith_rounded(Arith::CVT_S_WU, 0xff90c9b4u, 0, 0, RMM, fl), 0x4f7f90cau);
  EXPECT_EQ(arith_rounded(Arith::CVT_S_W, 0x7f800001u, 0, 0, RMM, fl), 0x4eff0000u);
  EXPECT_EQ(fl, NX);
}

// fsqrt.s reads one operand: its rs2 register (f[0], passed as `b`) is not an operand even
// when it holds a signalling NaN (the random instruction bodies found NV raised for it in RMM).
TEST(ArithRounded, SqrtIgnoresItsUnusedOperands) {
  for (unsigned rm : {RTZ, RDN, RUP, RMM}) {
    uint32_t fl = 0;
    EXPECT_EQ(arith_rounded(Arith::SQRT, 0x40800000u, 0x7f800001u, 0xff800001u, rm, fl),
              0x40000000u)
        << rm; // sqrt(4) = 2, exact
    EXPECT_EQ(fl, 0u) << rm;
  }
  // The operand itself still signals.
  uint32_t fl = 0;
  EXPECT_EQ(arith_rounded(Arith::SQRT, 0x7f800001u, 0, 0, RMM, fl), CANONICAL_NAN);
  EXPECT_EQ(fl, NV);
  // So do an addition's two operands, and not the unused third.
  fl = 0;
  EXPECT_EQ(arith_rounded(Arith::ADD, 0x3f800000u, 0x3f800000u, 0x7f800001u, RMM, fl), 0x40000000u);
  EXPECT_EQ(fl, 0u);
}

TEST(ToInt, SaturationAndRounding) {
  uint32_t fl = 0;
  EXPECT_EQ(to_int(0x4f000000u, RTZ, false, fl), 0x7fffffffu); // 2^31
  EXPECT_EQ(fl, NV);
  fl = 0;
  EXPECT_EQ(to_int(0xcf000000u, RTZ, false, fl), 0x80000000u); // -2^31
  EXPECT_EQ(fl, 0u);
  EXPECT_EQ(to_int(0x7fc00000u, RNE, true, fl), 0xffffffffu);
  EXPECT_EQ(to_int(0xff800000u, RNE, true, fl), 0u);
  fl = 0;
  EXPECT_EQ(to_int(0xbf000000u, RTZ, true, fl), 0u); // -0.5 -> -0: valid
  EXPECT_EQ(fl, NX);
  fl = 0;
  EXPECT_EQ(to_int(0xbf400000u, RNE, true, fl), 0u); // -0.75 -> -1: invalid
  EXPECT_EQ(fl, NV);
  fl = 0;
  EXPECT_EQ(to_int(0x40200000u, RMM, false, fl), 3u);
  EXPECT_EQ(to_int(0xc0200000u, RNE, false, fl), static_cast<uint32_t>(-2));
  EXPECT_EQ(to_int(0x7f7fffffu, RNE, false, fl), 0x7fffffffu);
}

TEST(MinMaxAndCompare, NanRules) {
  uint32_t fl = 0;
  EXPECT_EQ(fminmax(0x7fc00000u, 0x3f800000u, false, fl), 0x3f800000u);
  EXPECT_EQ(fl, 0u);
  EXPECT_EQ(fminmax(0x7f800001u, 0x7fc00001u, true, fl), CANONICAL_NAN);
  EXPECT_EQ(fl, NV);
  EXPECT_EQ(fminmax(0x80000000u, 0u, false, fl), 0x80000000u);
  EXPECT_EQ(fminmax(0x80000000u, 0u, true, fl), 0u);
  fl = 0;
  EXPECT_EQ(feq(0x7fc00000u, 0x7fc00000u, fl), 0u);
  EXPECT_EQ(fl, 0u);
  EXPECT_EQ(fle(0x7fc00000u, 0u, fl), 0u);
  EXPECT_EQ(fl, NV);
}

TEST(HostFlags, SimulatorMathDoesNotLeakIntoGuestFlags) {
  cpu::HartState s;
  // The simulator divides by zero and overflows on its own account...
  volatile float zero = 0.0f, big = 3e38f;
  volatile float junk = 1.0f / zero + big * big;
  (void)junk;
  // ...then the guest runs an exact addition: its fflags must stay clear.
  EXPECT_EQ(rne(s, 0x3f800000u, 0x3f800000u, [](float a, float b) { return a + b; }), 0x40000000u);
  EXPECT_EQ(s.fflags, 0u);
  // An inexact guest operation sets exactly NX.
  rne(s, 0x3f800000u, 0x33800001u, [](float a, float b) { return a + b; });
  EXPECT_EQ(s.fflags, NX);
}

TEST(Fma, SingleRoundingAndInvalid) {
  cpu::HartState s;
  // (1 + 2^-12)^2 - 1 = 2^-11 + 2^-24 exactly.
  EXPECT_EQ(fma_rne(s, 0x3f800800u, 0x3f800800u, 0xbf800000u), 0x3a000400u);
  EXPECT_EQ(s.fflags, 0u);
  EXPECT_EQ(fma_rne(s, 0x7f800000u, 0u, 0x7fc00000u), CANONICAL_NAN);
  EXPECT_EQ(s.fflags, NV);
  uint32_t fl = 0;
  EXPECT_EQ(arith_rounded(Arith::MADD, 0x7f800000u, 0u, 0x7fc00000u, RMM, fl), CANONICAL_NAN);
  EXPECT_EQ(fl, NV);
}

} // namespace
