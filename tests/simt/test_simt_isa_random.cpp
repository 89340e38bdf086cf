// The ISA differential test (firmware/isa/isa_random.h) on SIMT lanes: 77 threads (two waves
// over the 64 thread slots, the last warp partial) run four bodies of 1500 random instructions
// from their own initial states, so the bodies' random forward branches diverge and reconverge
// the lanes all the time; every thread's final registers, fcsr and scratch words must equal
// QEMU's. Both reconvergence policies, functional and timed.
#include "tests/simt/run_image.h"
#include "tests/support/isa_random_reference.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

constexpr uint32_t STATES = 0x80200000u;

void run_on_lanes(simt::Reconvergence policy, bool timed) {
  const std::vector<IsaRandomState> reference = test::isa_random_reference();
  const simt::test::ImageRun r =
      simt::test::run_image("simt_isa_random", policy, timed, ISA_RANDOM_THREADS, STATES,
                            static_cast<uint32_t>(ISA_RANDOM_STATES * sizeof(IsaRandomState) / 4));
  ASSERT_TRUE(r.done);
  const std::vector<IsaRandomState> got = r.as<IsaRandomState>();
  const std::string diff = test::compare_isa_random(reference, got, "SIMT lanes");
  EXPECT_TRUE(diff.empty()) << diff;
  EXPECT_GT(r.kernel.divergences, 1000u); // the random branches split the warps
  EXPECT_LT(r.kernel.efficiency(simt::test::small_params(policy).warp_size), 0.95);
}

TEST(SimtIsaRandom, LanesMatchQemuIpdom) {
  run_on_lanes(simt::Reconvergence::IPDOM, false);
}
TEST(SimtIsaRandom, LanesMatchQemuMinSpPcTimed) {
  run_on_lanes(simt::Reconvergence::MINSP_PC, true);
}

} // namespace
