#include "tests/support/isa_random_reference.h"

#include "tests/support/qemu.h"

#include <fmt/format.h>

#include <cstring>

namespace test {

std::vector<IsaRandomState> isa_random_reference() {
  return qemu_records<IsaRandomState>("isa_random_linux", ISA_RANDOM_STATES);
}

std::string compare_isa_random(const std::vector<IsaRandomState>& reference,
                               const std::vector<IsaRandomState>& got, const std::string& who,
                               unsigned max_lines) {
  if (got.size() != reference.size())
    return fmt::format("{}: {} states, the reference has {}", who, got.size(), reference.size());
  static_assert(sizeof(IsaRandomState) % 4 == 0);
  constexpr size_t WORDS = sizeof(IsaRandomState) / 4;
  std::string lines;
  uint64_t words = 0, states = 0;
  for (size_t s = 0; s < reference.size(); ++s) {
    uint32_t r[WORDS], g[WORDS];
    std::memcpy(r, &reference[s], sizeof r);
    std::memcpy(g, &got[s], sizeof g);
    bool differs = false;
    for (size_t w = 0; w < WORDS; ++w) {
      if (r[w] == g[w])
        continue;
      differs = true;
      if (words++ < max_lines) {
        const std::string what = w < 32    ? fmt::format("x{}", w)
                                 : w < 64  ? fmt::format("f{}", w - 32)
                                 : w == 64 ? std::string("fcsr")
                                 : w == 65 ? std::string("pad")
                                           : fmt::format("scratch word {}", w - 66);
        lines += fmt::format("  thread {} body {}: {}: reference {:#010x}, {} {:#010x}\n",
                             s / ISA_RANDOM_BODIES, s % ISA_RANDOM_BODIES, what, r[w], who, g[w]);
      }
    }
    states += differs;
  }
  if (!words)
    return {};
  return fmt::format("{}: {} words in {} of {} states differ from the QEMU reference (bodies: "
                     "isa_random_bodies.S in the firmware build)\n",
                     who, words, states, reference.size()) +
         lines;
}

} // namespace test
