// The timed SIMT core: issue slots, scoreboard latencies, coalesced-transaction cost and
// latency hiding across warps; and a timed kernel run whose cycles follow the memory latency.
#include "firmware/simt/tests/kernel_funcs.h"
#include "models/simt/core_timing.h"
#include "models/simt/simt_cluster.h"
#include "tests/support/simt/simt_test_memory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <random>
#include <vector>

namespace {

using simt::CoreTiming;
using simt::TimingParams;

constexpr uint32_t MUL_A0_A1_A2 = 0x02c58533;
constexpr uint32_t ADD_A3_A0_A0 = 0x00a506b3;
constexpr uint32_t LW_A0_0_A1 = 0x0005a503;
constexpr uint32_t ADD_A1_A0_A0 = 0x00a505b3;
constexpr uint32_t ADDI_T0_T0_1 = 0x00128293;
constexpr uint32_t SW_A0_0_A1 = 0x00a5a023;
constexpr uint32_t FLW_FA0_0_A1 = 0x0005a507;
constexpr uint32_t NOP = 0x00000013;

TimingParams params() {
  TimingParams p;
  p.issue_cycles = 2; // 16 threads on 8 lanes
  p.memory_latency = 100;
  return p;
}

TEST(CoreTiming, RegisterUseComesFromTheDecodeTable) {
  const auto sw = simt::reg_use(cpu::decode(SW_A0_0_A1));
  EXPECT_FALSE(sw.has_dst);
  ASSERT_EQ(sw.nsrc, 2u);
  const auto flw = simt::reg_use(cpu::decode(FLW_FA0_0_A1));
  EXPECT_TRUE(flw.has_dst);
  EXPECT_EQ(flw.dst, 32u + 10u);                            // f10
  EXPECT_FALSE(simt::reg_use(cpu::decode(NOP)).has_dst);    // x0 is never a dependence
  const auto trav = simt::reg_use(cpu::decode(0x0008050b)); // grug.trav a0, fa6
  ASSERT_EQ(trav.nsrc, 1u);
  EXPECT_EQ(trav.src[0], 32u + 16u);
  EXPECT_EQ(trav.dst, 10u);
}

TEST(CoreTiming, DependentInstructionWaitsForTheResult) {
  const TimingParams p = params();
  CoreTiming t(p, 1);
  EXPECT_EQ(t.issue(0, cpu::decode(MUL_A0_A1_A2), 0), 0u); // issues in cycles 0-1, result at 1+3
  EXPECT_EQ(t.issue(0, cpu::decode(ADD_A3_A0_A0), 0), 4u);
  EXPECT_EQ(t.finish_cycle(), 6u);
}

TEST(CoreTiming, IndependentInstructionsIssueBackToBack) {
  const TimingParams p = params();
  CoreTiming t(p, 1);
  EXPECT_EQ(t.issue(0, cpu::decode(ADDI_T0_T0_1), 0), 0u);
  EXPECT_EQ(t.issue(0, cpu::decode(MUL_A0_A1_A2), 0), 2u);
  EXPECT_EQ(t.busy_cycles(), 4u);
}

TEST(CoreTiming, UncoalescedLoadsCostATransactionEach) {
  const TimingParams p = params();
  CoreTiming one(p, 1), eight(p, 1);
  one.issue(0, cpu::decode(LW_A0_0_A1), 1);
  eight.issue(0, cpu::decode(LW_A0_0_A1), 8);
  EXPECT_EQ(one.issue(0, cpu::decode(ADD_A1_A0_A0), 0), 101u);
  EXPECT_EQ(eight.issue(0, cpu::decode(ADD_A1_A0_A0), 0), 108u);
}

TEST(CoreTiming, AcceleratorLatencyReplacesTheTable) {
  const TimingParams p = params();
  CoreTiming t(p, 1);
  const cpu::Decoded trav = cpu::decode(0x0008050b); // grug.trav a0, fa6 (custom-0)
  EXPECT_EQ(t.issue(0, trav, 0, 30), 0u);
  EXPECT_EQ(t.issue(0, cpu::decode(ADD_A3_A0_A0), 0), 31u); // a0 ready at 1 + 30
}

TEST(CoreTiming, OtherWarpsHideALoadLatency) {
  const TimingParams p = params();
  CoreTiming t(p, 2);
  t.issue(0, cpu::decode(LW_A0_0_A1), 1);
  EXPECT_EQ(t.issue(0, cpu::decode(ADD_A1_A0_A0), 0), 101u); // warp 0 stalls on a0
  // Warp 1, charged later, still takes the issue slots warp 0 left free.
  for (uint64_t i = 0; i < 20; ++i)
    EXPECT_EQ(t.issue(1, cpu::decode(ADDI_T0_T0_1), 0), 2 + 2 * i);
  EXPECT_EQ(t.finish_cycle(), 103u); // not 103 + 40: the 20 instructions were hidden
}

TEST(CoreTiming, TimedKernelCyclesFollowTheMemoryLatency) {
  uint64_t cycles[2] = {};
  const uint32_t latency[2] = {50, 400};
  for (int k = 0; k < 2; ++k) {
    simt::SimtParams sp;
    sp.cores = 2;
    sp.warps_per_core = 2;
    sp.stack_bytes = 4096;
    sp.timed = true;
    TimingParams tp;
    tp.memory_latency = latency[k];
    simt::test::SimtTestMemory mem(4u << 20, sp.thread_slots() * sp.stack_bytes);
    auto elf = std::make_shared<cpu::ElfImage>(
        cpu::ElfImage::load_file(GRUG_BINARY_DIR "/firmware/simt/tests/simt_test_kernels.elf"));
    mem.load(*elf);
    simt::SimtCluster cluster(sp, mem, nullptr, tp);
    cluster.load_image(elf);
    const uint32_t args = 0x80100000u, in = 0x80101000u, out = 0x80200000u, n = 64;
    mem.write32(args, in);
    mem.write32(args + 4, out);
    mem.write32(args + 8, n);
    for (uint32_t t = 0; t < n; ++t)
      mem.write32(in + 4 * t, t * 37);
    cluster.launch(*elf->symbol_address("k_all_entry"), args, n);
    cluster.run_to_completion();
    ASSERT_EQ(cluster.state(), simt::SimtCluster::State::DONE);
    for (uint32_t t = 0; t < n; ++t) {
      uint32_t expect[KERNEL_RESULTS];
      kernel_compute(t, t * 37, expect);
      ASSERT_EQ(mem.read32(out + 4 * (t * KERNEL_RESULTS)), expect[0]);
    }
    cycles[k] = cluster.kernel_cycles();
    // At least the issue slots of the busiest core's share of the warp instructions.
    EXPECT_GE(cycles[k], cluster.kernel().warp_instructions * 2 / sp.cores);
  }
  EXPECT_GT(cycles[1], cycles[0]);
}

// The shared reg_use() table under collisions: thousands of distinct instruction words on two
// cores that share one table give the operand-ready cycles of a scoreboard that calls
// reg_use() directly.
TEST(CoreTiming, SharedRegisterUseTableMatchesDirectRegUse) {
  TimingParams p = params();
  for (size_t c = 0; c < p.latency.size(); ++c)
    p.latency[c] = static_cast<uint32_t>(40 + 13 * c); // results outlive many issues
  const auto uses = std::make_shared<CoreTiming::UseTable>();
  CoreTiming a(p, 2, uses), b(p, 2, uses);
  struct Reference {
    uint64_t next[2] = {};
    uint64_t ready[2][64] = {};
  } ref[2];
  std::mt19937 rng(11);
  std::vector<cpu::Decoded> code;
  while (code.size() < 6000) {
    const cpu::Decoded d = cpu::decode(rng());
    const auto tc = cpu::insn_info(d.op).timing;
    if (d.op != cpu::Op::ILLEGAL && d.op != cpu::Op::CUSTOM0 && tc != cpu::TimingClass::LOAD &&
        tc != cpu::TimingClass::FLOAD)
      code.push_back(d);
  }
  for (size_t i = 0; i < code.size(); ++i) {
    const cpu::Decoded& d = code[i];
    const unsigned core = i % 2, warp = (i / 2) % 2;
    CoreTiming& t = core ? b : a;
    Reference& r = ref[core];
    const simt::RegUse u = simt::reg_use(d);
    uint64_t earliest = r.next[warp];
    for (unsigned k = 0; k < u.nsrc; ++k)
      earliest = std::max(earliest, r.ready[warp][u.src[k]]);
    ASSERT_EQ(t.earliest(warp, d), earliest) << i;
    const auto g = t.reserve(warp, earliest); // the port may fill (split) earlier free slots
    ASSERT_GE(g.first, earliest) << i;
    t.complete(warp, d, g, 0);
    r.next[warp] = g.end;
    if (u.has_dst)
      r.ready[warp][u.dst] =
          g.end - 1 + p.latency[static_cast<size_t>(cpu::insn_info(d.op).timing)];
  }
}

} // namespace
