/// The ISA differential test (firmware/isa/isa_random.h): four bodies of 1500 random RV32IMF
/// + Zicsr instructions (ALU, M, loads and stores of every width, F in every rounding mode,
/// conversions, fcsr accesses, forward branches and jumps), run for 77 threads' initial
/// states on the host core, every final register, fcsr and scratch word against QEMU's.

#include "tests/cpu/host_program.h"
#include "tests/support/isa_random_reference.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace {

TEST(IsaRandom, HostCoreMatchesQemuOnEveryState) {
  const std::vector<IsaRandomState> reference = test::isa_random_reference();
  const std::vector<IsaRandomState> got = test::run_host_program<IsaRandomState>(
      "isa_random_host", "isa_random_states", ISA_RANDOM_STATES);
  ASSERT_EQ(got.size(), size_t{ISA_RANDOM_STATES});
  const std::string diff = test::compare_isa_random(reference, got, "host core");
  EXPECT_TRUE(diff.empty()) << diff;
  // The bodies ran: most states end with accrued flags (a body may clear them late), and the
  // threads' states differ.
  size_t flagged = 0;
  for (const IsaRandomState& s : got)
    flagged += (s.fcsr & 0x1f) != 0;
  EXPECT_GT(flagged, got.size() * 3 / 4);
  EXPECT_NE(std::memcmp(&got[0], &got[ISA_RANDOM_BODIES], sizeof(IsaRandomState)), 0);
}

// The comparison names the thread, the body and the word.
TEST(IsaRandom, ComparisonNamesEveryDifference) {
  std::vector<IsaRandomState> reference(ISA_RANDOM_STATES), got;
  for (IsaRandomState& s : reference)
    std::memset(&s, 0, sizeof s);
  got = reference;
  EXPECT_EQ(test::compare_isa_random(reference, got, "x"), "");
  got[5 * ISA_RANDOM_BODIES + 2].x[17] = 7;
  got[9 * ISA_RANDOM_BODIES + 3].f[4] = 0x7fc00000u;
  got[9 * ISA_RANDOM_BODIES + 3].fcsr = 0x10;
  got[0].scratch[63] = 1;
  const std::string diff = test::compare_isa_random(reference, got, "x");
  EXPECT_NE(diff.find("x: 4 words in 3 of 308 states differ"), std::string::npos) << diff;
  EXPECT_NE(diff.find("thread 5 body 2: x17: reference 0x00000000, x 0x00000007"),
            std::string::npos)
      << diff;
  EXPECT_NE(diff.find("thread 9 body 3: f4: reference 0x00000000, x 0x7fc00000"), std::string::npos)
      << diff;
  EXPECT_NE(diff.find("thread 9 body 3: fcsr:"), std::string::npos) << diff;
  EXPECT_NE(diff.find("thread 0 body 0: scratch word 63:"), std::string::npos) << diff;
}

} // namespace
