#include "tests/support/qemu.h"

#include <fmt/format.h>

#include <cstdio>
#include <stdexcept>

namespace test {

std::vector<uint8_t> qemu_output(const std::string& program, size_t bytes) {
  const std::string command =
      fmt::format("qemu-riscv32 '{}/firmware/tests/{}.elf'", GRUG_BINARY_DIR, program);
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe)
    throw std::runtime_error(fmt::format("cannot run '{}'", command));
  std::vector<uint8_t> out(bytes + 1); // one more: a longer output is an error too
  const size_t got = std::fread(out.data(), 1, out.size(), pipe);
  const int status = ::pclose(pipe);
  if (status != 0 || got != bytes)
    throw std::runtime_error(fmt::format(
        "'{}' exited with status {} after writing {} of {} bytes{}", command, status, got, bytes,
        status == 127 << 8 ? ": qemu-riscv32 is not on PATH (tools/setup.sh installs qemu-user)"
                           : ""));
  out.resize(bytes);
  return out;
}

} // namespace test
