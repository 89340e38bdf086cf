/// `grugsim elf FILE`: runs a bare-metal RV32IMF ELF (linked at 0x80000000) on the host core.
/// Exit status (command.h): 0 when the program exits with 0 through tohost or sim-control, 1
/// when it exits with another code (printed; --pass-exit-code exits with the code itself), 3
/// after a fault or the instruction limit. The statistics and the memory dumps are written
/// either way; when one cannot be written the error names it and a status of 0 becomes 1.

#include "models/cli/command.h"
#include "models/cli/memory_options.h"
#include "models/cpu/elf_image.h"
#include "models/platform/elf_run.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cli {

namespace {

struct ElfOptions {
  std::string file;
  std::string stats_file;
  std::vector<std::string> dumps; ///< ADDR:BYTES=FILE
  std::vector<std::string> config_files;
  std::vector<std::string> flag_sets; ///< from --max-instructions, --trace, --gdb, --gdb-wait
  std::vector<std::string> sets;      ///< --set, applied last
  std::vector<std::pair<std::string, std::string>> counts; ///< (option, value) to check
  bool pass_exit_code = false;
};

int run_elf_command(const ElfOptions& o) {
  platform::ElfRunOptions opts;
  opts.elf_path = o.file;
  for (const auto& [option, value] : o.counts)
    parse_count(option, value, 0, UINT64_MAX, "no limit");
  apply_config(opts.config, o.config_files, o.flag_sets, o.sets);
  std::vector<DumpSpec> dumps;
  if (!o.dumps.empty()) {
    const cpu::ElfImage elf = cpu::ElfImage::load_file(o.file);
    for (const auto& spec : o.dumps) {
      dumps.push_back(parse_dump(elf, spec));
      opts.dumps.push_back({dumps.back().address, dumps.back().size});
    }
  }
  platform::ElfRunResult r;
  try {
    r = platform::run_elf(opts);
  } catch (const std::invalid_argument& e) { // a dump outside memory, before the run
    throw std::runtime_error(fmt::format("--dump: {}", e.what()));
  }
  std::fflush(stdout);
  fmt::print(stderr,
             "grugsim: {} instructions in {:.3f} s host time: {:.1f} MIPS ({:.3f} s CPU time: "
             "{:.1f} MIPS)\n",
             r.instructions, r.host_seconds, r.mips(), r.cpu_seconds, r.cpu_mips());
  // Each output on its own: a failed one is reported, naming the file, and the rest written.
  bool write_failed = false;
  const auto report = [&](const std::exception& e) {
    fmt::print(stderr, "grugsim: error: {}\n", e.what());
    write_failed = true;
  };
  if (!o.stats_file.empty()) {
    try {
      std::ofstream out(o.stats_file);
      if (!out)
        throw std::runtime_error(fmt::format("--stats {}: cannot open for writing: {}",
                                             o.stats_file, std::strerror(errno)));
      out << r.stats.dump(2) << '\n';
      out.close(); // a full disk shows only when the buffer is flushed
      if (!out)
        throw std::runtime_error(fmt::format("--stats {}: write failed", o.stats_file));
    } catch (const std::exception& e) {
      report(e);
    }
  }
  for (size_t i = 0; i < dumps.size(); ++i) {
    try {
      write_dump(dumps[i], r.dumps[i].data(), r.dumps[i].size());
    } catch (const std::exception& e) {
      report(e);
    }
  }
  if (r.stop != host::HostCore::Stop::EXIT)
    return STATUS_INCOMPLETE; // the fault report is printed by the run
  if (r.exit_code != 0 && !o.pass_exit_code)
    fmt::print(stderr, "grugsim elf: the program exited with code {}\n", r.exit_code);
  const int status = o.pass_exit_code   ? r.exit_code
                     : r.exit_code == 0 ? STATUS_OK
                                        : STATUS_CHECK_FAILED;
  if (write_failed && status == 0) {
    fmt::print(stderr, "grugsim: the program exited with 0, but an output was not written\n");
    return STATUS_CHECK_FAILED;
  }
  return status;
}

} // namespace

void add_elf_command(CLI::App& app, Action& action) {
  auto opts = std::make_shared<ElfOptions>();
  CLI::App* cmd = app.add_subcommand(
      "elf", "Run a bare-metal RV32IMF ELF on the host core; exit status 0 when it exits with 0, "
             "1 with another code, 3 after a fault or the instruction limit");
  cmd->add_option("file", opts->file, "ELF executable linked at 0x80000000")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option_function<std::string>(
      "--max-instructions",
      [opts](const std::string& v) {
        opts->counts.push_back({"--max-instructions", v});
        opts->flag_sets.push_back("host.max_instructions=" + v);
      },
      "Stop with a runaway fault after N instructions (config key host.max_instructions; 0: no "
      "limit)");
  cmd->add_option("--stats", opts->stats_file, "Write statistics as JSON to FILE");
  cmd->add_option_function<std::string>(
      "--trace", [opts](const std::string& v) { opts->flag_sets.push_back("host.trace=" + v); },
      "Write an instruction trace to FILE: one line per retired instruction (index, pc, word, "
      "disassembly, register and memory written) and per trap, interrupt and limit stop (config "
      "key host.trace)");
  cmd->add_option("--dump", opts->dumps,
                  "Write BYTES of memory at ADDR (a number or a symbol) to FILE after the run, "
                  "a fault's included: ADDR:BYTES=FILE (repeatable)");
  cmd->add_flag("--pass-exit-code", opts->pass_exit_code,
                "Exit with the program's own exit code (0-255) instead of 1 for a non-zero one");
  add_gdb_options(*cmd, opts->flag_sets);
  cmd->add_option("--config", opts->config_files, "JSON configuration file (repeatable)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", opts->sets, "Set a config key: --set host.quantum_ns=100 (repeatable)");
  cmd->callback([opts, &action] { action = [opts] { return run_elf_command(*opts); }; });
}

} // namespace cli
