// The project's instruction tests (firmware/isa/rv32im.S, fp.c: M edge cases, F with every
// rounding mode, fflags, NaN rules, fcvt saturation, fclass, fsqrt, fused multiply-add) run on
// every lane of the SIMT cluster, under both reconvergence policies and in timed mode, with a
// partial last warp: each lane must report 0 (the number of a failing check otherwise). The
// host core runs the same programs in tests/cpu.
#include "tests/simt/run_image.h"

#include <gtest/gtest.h>

#include <string>

namespace {

constexpr uint32_t RESULTS = 0x80400000u;
constexpr uint32_t SENTINEL = 0xa5a5a5a5u;

void run_on_every_lane(const std::string& image, simt::Reconvergence policy, bool timed) {
  const uint32_t threads = 77; // two waves over the 64 slots, the last warp partial
  const simt::test::ImageRun r =
      simt::test::run_image(image, policy, timed, threads, RESULTS, threads + 1, SENTINEL);
  ASSERT_TRUE(r.done);
  for (uint32_t t = 0; t < threads; ++t)
    EXPECT_EQ(r.words[t], 0u) << image << ": thread " << t << " failed the check with this number";
  EXPECT_EQ(r.words[threads], SENTINEL);
  EXPECT_GT(r.kernel.lane_instructions, 100u * threads);
}

TEST(SimtIsa, Rv32imOnEveryLaneIpdom) {
  run_on_every_lane("simt_isa_rv32im", simt::Reconvergence::IPDOM, false);
}
TEST(SimtIsa, Rv32imOnEveryLaneMinSpPcTimed) {
  run_on_every_lane("simt_isa_rv32im", simt::Reconvergence::MINSP_PC, true);
}
TEST(SimtIsa, FloatOnEveryLaneIpdom) {
  run_on_every_lane("simt_isa_fp", simt::Reconvergence::IPDOM, false);
}
TEST(SimtIsa, FloatOnEveryLaneMinSpPcTimed) {
  run_on_every_lane("simt_isa_fp", simt::Reconvergence::MINSP_PC, true);
}

} // namespace
