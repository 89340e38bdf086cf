/// The ISA differential test (firmware/tests/isa_random.h): four bodies of 1500 random RV32IMF
/// + Zicsr instructions (ALU, M, loads and stores of every width, F in every rounding mode,
/// conversions, fcsr accesses, forward branches and jumps), run for 77 threads' initial
/// states on the host core, every final register, fcsr and scratch word against QEMU's.

#include "models/cpu/elf_image.h"
#include "models/platform/elf_run.h"
#include "tests/support/isa_random_reference.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace {

const std::string HOST_ELF = GRUG_BINARY_DIR "/firmware/tests/isa_random_host.elf";

TEST(IsaRandom, HostCoreMatchesQemuOnEveryState) {
  const std::vector<IsaRandomState> reference = test::isa_random_reference();
  const cpu::ElfImage elf = cpu::ElfImage::load_file(HOST_ELF);
  const auto states = elf.symbol_address("isa_random_states");
  ASSERT_TRUE(states) << HOST_ELF << " has no isa_random_states symbol";

  platform::ElfRunOptions o;
  o.elf_path = HOST_ELF;
  o.config.set_from_string("uart.echo_stdout=false");
  o.config.set_from_string("host.max_instructions=100000000");
  o.dumps.push_back({*states, static_cast<uint32_t>(ISA_RANDOM_STATES * sizeof(IsaRandomState))});
  const platform::ElfRunResult r = platform::run_elf(o);
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT) << (r.fault ? r.fault->to_string() : "");
  ASSERT_EQ(r.exit_code, 0);
  ASSERT_EQ(r.dumps.size(), 1u);

  std::vector<IsaRandomState> got(ISA_RANDOM_STATES);
  ASSERT_EQ(r.dumps[0].size(), got.size() * sizeof(IsaRandomState));
  std::memcpy(got.data(), r.dumps[0].data(), r.dumps[0].size());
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
