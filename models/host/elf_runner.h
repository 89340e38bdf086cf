#pragma once
/// Runs a bare-metal RV32IMF ELF on one host core with the MiniSoc (what `grugsim elf`,
/// the firmware tests and bench_cpu do). Elaborates and runs SystemC: once per process.

#include "models/cpu/fault_report.h"
#include "models/host/host_core.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

namespace host {

struct ElfRunOptions {
  std::string elf_path;
  uint64_t max_instructions = 0; ///< 0: unlimited
  uint64_t dram_bytes = uint64_t{256} << 20;
  sc_core::sc_time quantum = sc_core::sc_time(1, sc_core::SC_US);
  std::FILE* uart_out = stdout;
};

struct ElfRunResult {
  HostCore::Stop stop = HostCore::Stop::RUNNING;
  int exit_code = 0;
  std::optional<cpu::FaultReport> fault;
  uint64_t instructions = 0;
  double host_seconds = 0; ///< wall clock
  double cpu_seconds = 0;  ///< process CPU time (what MIPS is computed from on a shared host)
  std::string uart_text;
  nlohmann::json stats;
  double mips() const { return host_seconds > 0 ? instructions / host_seconds / 1e6 : 0; }
  double cpu_mips() const { return cpu_seconds > 0 ? instructions / cpu_seconds / 1e6 : 0; }
};

/// Throws cpu::ElfError for a file that cannot be loaded.
ElfRunResult run_elf(const ElfRunOptions& options);

} // namespace host
