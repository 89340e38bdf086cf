#pragma once
/// The ISA differential test (firmware/isa/isa_random.h: random RV32IMF + Zicsr bodies, each
/// thread from its own initial state) against QEMU's Linux user mode.

#include "firmware/isa/isa_random.h"

#include <string>
#include <vector>

namespace test {

/// The reference states: isa_random_linux.elf under qemu-riscv32 (test::qemu_output()).
std::vector<IsaRandomState> isa_random_reference();

/// Empty when `got` equals `reference`; otherwise a report for `who`: how many states and
/// words differ, then the first `max_lines` differing words, each with its thread, body and
/// register (x, f, fcsr) or scratch word, the reference's value and `who`'s.
std::string compare_isa_random(const std::vector<IsaRandomState>& reference,
                               const std::vector<IsaRandomState>& got, const std::string& who,
                               unsigned max_lines = 24);

} // namespace test
