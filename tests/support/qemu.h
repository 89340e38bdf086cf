#pragma once
/// The independent reference of the ISA tests: a program of firmware/tests built for QEMU's
/// Linux user mode (linux_user.h) run under qemu-riscv32 (tools/setup.sh installs qemu-user).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace test {

/// The `bytes` bytes the build's firmware/tests/`program`.elf writes to stdout under
/// qemu-riscv32 (from PATH). Throws std::runtime_error naming the command when it cannot run,
/// fails or writes another size.
std::vector<uint8_t> qemu_output(const std::string& program, size_t bytes);

} // namespace test
