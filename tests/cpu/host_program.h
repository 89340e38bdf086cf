#pragma once
/// Runs a program of the build's firmware/tests on the host core to its exit and reads an
/// array of it back by symbol: what the ISA tests on the host core share.

#include "models/cpu/elf_image.h"
#include "models/platform/elf_run.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace test {

/// The `count` objects of type T at `symbol` after firmware/tests/`program`.elf exits 0;
/// empty, with a gtest failure saying why, when the symbol is missing or the run does not.
template <typename T>
std::vector<T> run_host_program(const std::string& program, const std::string& symbol, size_t count,
                                uint64_t max_instructions = 200'000'000) {
  const std::string path = GRUG_BINARY_DIR "/firmware/tests/" + program + ".elf";
  const auto address = cpu::ElfImage::load_file(path).symbol_address(symbol);
  if (!address) {
    ADD_FAILURE() << path << " has no symbol " << symbol;
    return {};
  }
  platform::ElfRunOptions o;
  o.elf_path = path;
  o.config.set_from_string("uart.echo_stdout=false");
  o.config.set_from_string("host.max_instructions=" + std::to_string(max_instructions));
  o.dumps.push_back({*address, static_cast<uint32_t>(count * sizeof(T))});
  const platform::ElfRunResult r = platform::run_elf(o);
  if (r.stop != host::HostCore::Stop::EXIT || r.exit_code != 0) {
    ADD_FAILURE() << program << " did not exit 0: "
                  << (r.fault ? r.fault->to_string() : "exit code " + std::to_string(r.exit_code));
    return {};
  }
  std::vector<T> out(count);
  std::memcpy(out.data(), r.dumps.at(0).data(), count * sizeof(T));
  return out;
}

} // namespace test
