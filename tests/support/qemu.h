#pragma once
/// The independent reference of the ISA tests: a program of firmware/tests built for QEMU's
/// Linux user mode (linux_user.h) run under qemu-riscv32 (tools/setup.sh installs qemu-user).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace test {

/// The `bytes` bytes the build's firmware/tests/`program`.elf writes to stdout under
/// qemu-riscv32 (from PATH). Throws std::runtime_error naming the command when it cannot run,
/// fails or writes another size.
std::vector<uint8_t> qemu_output(const std::string& program, size_t bytes);

/// qemu_output() as `count` objects of type T (records the program writes back to back).
template <typename T>
std::vector<T> qemu_records(const std::string& program, size_t count) {
  const std::vector<uint8_t> bytes = qemu_output(program, count * sizeof(T));
  std::vector<T> out(count);
  std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

} // namespace test
