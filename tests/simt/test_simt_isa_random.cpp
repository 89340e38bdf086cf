// The ISA differential test (firmware/tests/isa_random.h) on SIMT lanes: 77 threads (two waves
// over the 64 thread slots, the last warp partial) run four bodies of 1500 random instructions
// from their own initial states, so the bodies' random forward branches diverge and reconverge
// the lanes all the time; every thread's final registers, fcsr and scratch words must equal
// QEMU's. Both reconvergence policies, functional and timed.
#include "models/simt/simt_cluster.h"
#include "tests/simt/simt_test_memory.h"
#include "tests/support/isa_random_reference.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr uint32_t STATES = 0x80200000u;

void run_on_lanes(simt::Reconvergence policy, bool timed) {
  const std::vector<IsaRandomState> reference = test::isa_random_reference();
  simt::SimtParams p = simt::test::small_params(policy);
  p.timed = timed;
  simt::test::SimtTestMemory mem(8u << 20, p.thread_slots() * p.stack_bytes);
  auto elf = std::make_shared<const cpu::ElfImage>(
      cpu::ElfImage::load_file(GRUG_BINARY_DIR "/firmware/simt/simt_isa_random.elf"));
  mem.load(*elf);
  simt::SimtCluster cluster(p, mem, nullptr);
  cluster.load_image(elf);
  constexpr uint32_t WORDS = ISA_RANDOM_STATES * sizeof(IsaRandomState) / 4;
  for (uint32_t w = 0; w < WORDS; ++w)
    mem.write32(STATES + 4 * w, 0xa5a5a5a5u);
  cluster.launch(elf->entry(), STATES, ISA_RANDOM_THREADS);
  cluster.run_to_completion();
  ASSERT_EQ(cluster.state(), simt::SimtCluster::State::DONE)
      << (cluster.fault() ? cluster.fault()->report.to_string() : "");
  std::vector<uint32_t> words(WORDS);
  for (uint32_t w = 0; w < WORDS; ++w)
    words[w] = mem.read32(STATES + 4 * w);
  std::vector<IsaRandomState> got(ISA_RANDOM_STATES);
  std::memcpy(got.data(), words.data(), WORDS * 4);
  const std::string diff = test::compare_isa_random(reference, got, "SIMT lanes");
  EXPECT_TRUE(diff.empty()) << diff;
  const auto& k = cluster.kernel();
  EXPECT_GT(k.divergences, 1000u); // the random branches split the warps
  EXPECT_LT(k.efficiency(p.warp_size), 0.95);
}

TEST(SimtIsaRandom, LanesMatchQemuIpdom) {
  run_on_lanes(simt::Reconvergence::IPDOM, false);
}
TEST(SimtIsaRandom, LanesMatchQemuMinSpPcTimed) {
  run_on_lanes(simt::Reconvergence::MINSP_PC, true);
}

} // namespace
