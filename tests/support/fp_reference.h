#pragma once
/// The F and M differential vectors (firmware/isa/fp_vectors.h) against an independent
/// reference: QEMU's softfloat, through fp_vectors_linux.elf under qemu-riscv32 (Linux user
/// mode; tools/setup.sh installs qemu-user).

#include "firmware/isa/fp_vectors.h"

#include <string>
#include <vector>

namespace test {

/// The reference records: fp_vectors_linux.elf under qemu-riscv32 (test::qemu_output()).
std::vector<FpvRecord> fp_reference_records();

/// The vectors' operation, rounding variant and operands, as one line of a report.
std::string describe_fp_vector(uint32_t group, uint32_t vector);

/// Empty when `got` equals `reference` record for record; otherwise a report for `who`: the
/// number of differing records per operation and variant, then the first `max_lines` of them,
/// each with its operands, the reference's result and flags, and `who`'s.
std::string compare_fp_records(const std::vector<FpvRecord>& reference,
                               const std::vector<FpvRecord>& got, const std::string& who,
                               unsigned max_lines = 24);

} // namespace test
