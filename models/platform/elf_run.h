#pragma once
/// Runs a bare-metal RV32IMF ELF on the platform's host core (what `grugsim elf`, the
/// firmware tests and bench_cpu do). Elaborates and runs SystemC: once per process.

#include "models/cpu/fault_report.h"
#include "models/host/host_core.h"
#include "tlm/config.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace platform {

/// A byte range of global memory.
struct MemoryRange {
  uint32_t address = 0;
  uint32_t size = 0;
};

struct ElfRunOptions {
  std::string elf_path;
  vp::Config config; ///< values given (file, --set); the platform declares the keys
  /// Memory read back after the run (ElfRunResult::dumps, in this order), checked before it.
  std::vector<MemoryRange> dumps;
};

struct ElfRunResult {
  host::HostCore::Stop stop = host::HostCore::Stop::RUNNING;
  int exit_code = 0;
  std::optional<cpu::FaultReport> fault; ///< why the run stopped, when not an exit
  uint64_t instructions = 0;
  double host_seconds = 0; ///< wall clock
  double cpu_seconds = 0;  ///< process CPU time (what MIPS is computed from on a shared host)
  std::string uart_text;
  nlohmann::json stats;                    ///< every block's statistics (flat, docs/stats.md)
  nlohmann::json config;                   ///< the effective configuration
  std::vector<std::vector<uint8_t>> dumps; ///< ElfRunOptions::dumps' bytes, after the run
  double mips() const { return host_seconds > 0 ? instructions / host_seconds / 1e6 : 0; }
  double cpu_mips() const { return cpu_seconds > 0 ? instructions / cpu_seconds / 1e6 : 0; }
};

/// The report of a run whose simulation ran out of events while `core` still runs (asleep in
/// wfi with no interrupt source left); logged as an error. `elf` names the function.
cpu::FaultReport deadlock_report(host::HostCore& core, const cpu::ElfImage& elf);

/// Throws cpu::ElfError for a file that cannot be loaded, vp::ConfigError for a bad or
/// unknown config key and std::invalid_argument for a dump outside global memory. A fault or
/// runaway is not an exception: it is in the result.
ElfRunResult run_elf(ElfRunOptions& options);

} // namespace platform
