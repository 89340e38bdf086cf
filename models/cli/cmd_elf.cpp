/// `grugsim elf FILE`: runs a bare-metal RV32IMF ELF (linked at 0x80000000) on the host core
/// and exits with its tohost / sim-control code; 255 after a fault or the instruction limit.

#include "models/cli/command.h"
#include "models/host/elf_runner.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <memory>
#include <stdexcept>

namespace cli {

namespace {

constexpr int FAULT_STATUS = 255;

struct ElfOptions {
  std::string file;
  uint64_t max_instructions = 0;
  std::string stats_file;
  uint64_t memory_mib = 256;
  double quantum_ns = 1000;
};

int run_elf_command(const ElfOptions& o) {
  host::ElfRunOptions opts;
  opts.elf_path = o.file;
  opts.max_instructions = o.max_instructions;
  opts.dram_bytes = o.memory_mib << 20;
  opts.quantum = sc_core::sc_time(o.quantum_ns, sc_core::SC_NS);
  const host::ElfRunResult r = host::run_elf(opts);
  std::fflush(stdout);
  fmt::print(stderr,
             "grugsim: {} instructions in {:.3f} s host time: {:.1f} MIPS ({:.3f} s CPU time: "
             "{:.1f} MIPS)\n",
             r.instructions, r.host_seconds, r.mips(), r.cpu_seconds, r.cpu_mips());
  if (!o.stats_file.empty()) {
    nlohmann::json j = r.stats;
    j["host.host_seconds"] = {{"type", "scalar"},
                              {"value", r.host_seconds},
                              {"unit", "s"},
                              {"desc", "host wall-clock time of the simulation"}};
    j["host.mips"] = {{"type", "scalar"},
                      {"value", r.mips()},
                      {"unit", "MIPS"},
                      {"desc", "simulated instructions per host second / 1e6"}};
    std::ofstream out(o.stats_file);
    if (!out)
      throw std::runtime_error(fmt::format("--stats {}: cannot open for writing", o.stats_file));
    out << j.dump(2) << '\n';
  }
  if (r.stop == host::HostCore::Stop::EXIT)
    return r.exit_code;
  return FAULT_STATUS;
}

} // namespace

void add_elf_command(CLI::App& app, Action& action) {
  auto opts = std::make_shared<ElfOptions>();
  CLI::App* cmd = app.add_subcommand(
      "elf", "Run a bare-metal RV32IMF ELF on the host core; exit with its tohost/sim-control code "
             "(255 after a fault)");
  cmd->add_option("file", opts->file, "ELF executable linked at 0x80000000")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--max-instructions", opts->max_instructions,
                  "Stop with a runaway fault after N instructions (0: no limit)");
  cmd->add_option("--stats", opts->stats_file, "Write statistics as JSON to FILE");
  cmd->add_option("--memory-mib", opts->memory_mib, "DRAM size at 0x80000000 in MiB")
      ->check(CLI::Range(1, 2048));
  cmd->add_option("--quantum-ns", opts->quantum_ns, "Temporal-decoupling quantum in ns")
      ->check(CLI::PositiveNumber);
  cmd->callback([opts, &action] { action = [opts] { return run_elf_command(*opts); }; });
}

} // namespace cli
