// The project's instruction tests (firmware/tests/rv32im.S, fp.c: M edge cases, F with every
// rounding mode, fflags, NaN rules, fcvt saturation, fclass, fsqrt, fused multiply-add) run on
// every lane of the SIMT cluster, under both reconvergence policies and in timed mode, with a
// partial last warp: each lane must report 0 (the number of a failing check otherwise). The
// host core runs the same programs in tests/cpu.
#include "models/simt/simt_cluster.h"
#include "tests/simt/simt_test_memory.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace {

constexpr uint32_t RESULTS = 0x80400000u;
constexpr uint32_t SENTINEL = 0xa5a5a5a5u;

void run_on_every_lane(const std::string& image, simt::Reconvergence policy, bool timed) {
  simt::SimtParams p = simt::test::small_params(policy);
  p.timed = timed;
  simt::test::SimtTestMemory mem(8u << 20, p.thread_slots() * p.stack_bytes);
  auto elf = std::make_shared<const cpu::ElfImage>(
      cpu::ElfImage::load_file(GRUG_BINARY_DIR "/firmware/simt/" + image + ".elf"));
  mem.load(*elf);
  simt::SimtCluster cluster(p, mem, nullptr);
  cluster.load_image(elf);
  const uint32_t threads = 77; // two waves over the 64 slots, the last warp partial
  for (uint32_t t = 0; t < threads + 1; ++t)
    mem.write32(RESULTS + 4 * t, SENTINEL);
  cluster.launch(elf->entry(), RESULTS, threads);
  cluster.run_to_completion();
  ASSERT_EQ(cluster.state(), simt::SimtCluster::State::DONE)
      << (cluster.fault() ? cluster.fault()->report.to_string() : "");
  for (uint32_t t = 0; t < threads; ++t)
    EXPECT_EQ(mem.read32(RESULTS + 4 * t), 0u)
        << image << ": thread " << t << " failed the check with this number";
  EXPECT_EQ(mem.read32(RESULTS + 4 * threads), SENTINEL);
  EXPECT_GT(cluster.kernel().lane_instructions, 100u * threads);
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
