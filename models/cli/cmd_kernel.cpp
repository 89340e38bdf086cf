/// `grugsim kernel ELF --threads N`: runs a SIMT kernel image (firmware/simt/runtime/link.ld,
/// linked at 0x80000000) on the platform's SIMT cluster with no host program; a
/// platform::KernelLauncher on the bus starts it through the launch registers. Exits 0 on
/// completion, 3 (STATUS_INCOMPLETE) with the fault report on a fault or when the kernel does not
/// complete; the statistics and the memory dumps are written either way.

#include "firmware/include/platform_map.h"
#include "models/cli/command.h"
#include "models/cli/memory_options.h"
#include "models/cpu/elf_image.h"
#include "models/platform/kernel_launcher.h"
#include "models/platform/platform.h"
#include "models/simt/generated/simt_regs.h"
#include "models/simt/simt_cluster.h"
#include "tlm/config.h"
#include "tlm/simulate.h"
#include "tlm/stats.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <systemc>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cli {

namespace {

namespace rdl = simt::simt_regs;

struct KernelOptions {
  std::string file;
  std::string entry;   ///< symbol or address; empty: the ELF entry
  std::string threads; ///< checked before the run: 1 to SimtCluster::MAX_LAUNCH_THREADS
  std::string arg = "0";
  std::vector<std::string> loads; ///< ADDR=FILE
  std::vector<std::string> dumps; ///< ADDR:BYTES=FILE
  std::vector<std::string> config_files;
  std::vector<std::string> flag_sets;        ///< from --mode, --max-instructions, --trace, --gdb...
  std::vector<std::string> sets;             ///< --set, applied last
  std::vector<std::string> max_instructions; ///< --max-instructions values, checked first
  std::string stats_file;
};

/// A byte range of global memory named by a command-line option.
struct MemoryRange {
  uint64_t address = 0;
  uint64_t size = 0;
  std::string file;
};

/// Checks that [address, address + size) lies in global memory.
void check_in_memory(const std::string& option, const std::string& spec, uint64_t address,
                     uint64_t size, uint64_t memory_size) {
  const uint64_t end = uint64_t{PLATFORM_DRAM_BASE} + memory_size;
  if (address < PLATFORM_DRAM_BASE || address >= end || size > end - address)
    throw std::runtime_error(
        fmt::format("{} {}: [{:#x}, {:#x}) is not inside global memory [{:#x}, {:#x})", option,
                    spec, address, address + size, uint64_t{PLATFORM_DRAM_BASE}, end));
}

/// --load ADDR=FILE: the file's bytes, to be written at ADDR (a number or a symbol of `elf`).
MemoryRange parse_load(const cpu::ElfImage& elf, const std::string& spec,
                       std::vector<uint8_t>& bytes) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 >= spec.size())
    throw std::runtime_error(
        fmt::format("--load {}: expected ADDR=FILE (ADDR a number or a symbol)", spec));
  MemoryRange r;
  r.address = resolve_address(elf, "--load " + spec + ": ADDR", spec.substr(0, eq));
  r.file = spec.substr(eq + 1);
  std::ifstream in(r.file, std::ios::binary);
  if (!in)
    throw std::runtime_error(fmt::format("--load {}: cannot open '{}' for reading", spec, r.file));
  bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (bytes.empty())
    throw std::runtime_error(fmt::format("--load {}: '{}' is empty", spec, r.file));
  r.size = bytes.size();
  return r;
}

int run_kernel_command(const KernelOptions& o) {
  const uint32_t threads = static_cast<uint32_t>(
      parse_count("--threads", o.threads, 1, simt::SimtCluster::MAX_LAUNCH_THREADS));
  for (const std::string& v : o.max_instructions)
    parse_count("--max-instructions", v, 0, UINT64_MAX, "no limit");
  vp::Config config;
  apply_config(config, o.config_files, o.flag_sets, o.sets);

  auto elf = std::make_shared<cpu::ElfImage>(cpu::ElfImage::load_file(o.file));
  platform::KernelLauncher::Launch launch;
  launch.entry = o.entry.empty() ? elf->entry() : resolve_address(*elf, "--entry", o.entry);
  launch.arg = resolve_address(*elf, "--arg", o.arg);
  launch.threads = threads;

  // The GDB stub debugs the host core, which runs no program here: refused before it listens.
  if (host::GdbStub::Params::from_config(config).port != 0)
    throw std::runtime_error(
        "--gdb / gdb.port: the GDB stub debugs the host core, which runs no program in grugsim "
        "kernel (the SIMT warps are threads of that stub only); use grugsim elf or grugsim run");
  vp::StatGroup stats("");
  platform::Platform soc("platform", config, stats);
  config.check_unused();
  const uint64_t memory_size = soc.dram.params().size;

  // Inputs are checked before anything runs, so a bad one costs no simulation.
  std::vector<std::pair<MemoryRange, std::vector<uint8_t>>> loads;
  for (const auto& spec : o.loads) {
    std::vector<uint8_t> bytes;
    MemoryRange r = parse_load(*elf, spec, bytes);
    check_in_memory("--load", spec, r.address, r.size, memory_size);
    loads.emplace_back(std::move(r), std::move(bytes));
  }
  std::vector<DumpSpec> dumps;
  for (const auto& spec : o.dumps) {
    dumps.push_back(parse_dump(*elf, spec));
    check_in_memory("--dump", spec, dumps.back().address, dumps.back().size, memory_size);
  }

  // The kernel image, labelled as one region for the per-region byte statistics; then the
  // --load files (labelled when they do not overlap a labelled range).
  elf->check_fits({{PLATFORM_DRAM_BASE, memory_size}});
  uint64_t lo = UINT64_MAX, hi = 0;
  elf->write_segments([&](uint32_t addr, const uint8_t* data, uint32_t size) {
    soc.dram.write(addr - PLATFORM_DRAM_BASE, data, size);
    lo = std::min<uint64_t>(lo, addr);
    hi = std::max<uint64_t>(hi, uint64_t{addr} + size);
  });
  std::vector<std::pair<uint64_t, uint64_t>> labelled;
  if (hi > lo) {
    soc.load_region("kernel", lo, nullptr, hi - lo);
    labelled.emplace_back(lo, hi);
  }
  for (size_t i = 0; i < loads.size(); ++i) {
    const MemoryRange& r = loads[i].first;
    soc.dram.write(r.address - PLATFORM_DRAM_BASE, loads[i].second.data(), r.size);
    const bool overlaps = std::any_of(labelled.begin(), labelled.end(), [&](const auto& l) {
      return r.address < l.second && l.first < r.address + r.size;
    });
    if (!overlaps) {
      soc.load_region(fmt::format("load{}", i), r.address, nullptr, r.size);
      labelled.emplace_back(r.address, r.address + r.size);
    }
  }
  soc.simt.load_image(elf);
  // No host program: the host core stops before its first instruction.
  soc.host.request_exit(0);
  platform::KernelLauncher launcher("launcher", soc, launch);
  launcher.bus.bind(soc.bus.initiator_socket("launcher"));

  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  const auto t0 = std::chrono::steady_clock::now();
  vp::simulate();
  const double host_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const platform::KernelLauncher::Outcome& out = launcher.outcome();
  const simt::SimtCluster& cluster = soc.simt.cluster();
  const simt::SimtCluster::KernelSummary& k = cluster.kernel();
  const double efficiency = k.efficiency(cluster.params().warp_size);
  const double lane_rate = host_s > 0 ? static_cast<double>(k.lane_instructions) / host_s : 0.0;

  vp::StatGroup& sim = stats.child("sim");
  sim.counter("cycles", "cycles", "simulated cycles from CTRL.START to the completion interrupt") +=
      out.cycles;
  sim.scalar("host_seconds", "s", "host wall-clock time of the simulation").set(host_s);
  sim.scalar("lane_instructions_per_second", "1/s", "simulated lane instructions per host second")
      .set(lane_rate);
  if (!o.stats_file.empty()) {
    try {
      stats.write_json(o.stats_file);
    } catch (const std::exception& e) {
      throw OutputError(e.what());
    }
  }
  for (const DumpSpec& d : dumps) {
    std::vector<uint8_t> bytes(d.size);
    soc.dram.read(d.address - PLATFORM_DRAM_BASE, bytes.data(), bytes.size());
    write_dump(d, bytes.data(), bytes.size());
  }

  std::fflush(stdout);
  fmt::print(stderr,
             "grugsim kernel: {} at {:#010x}, {} threads: {} warp instructions, {} lane "
             "instructions, SIMT efficiency {:.3f}, {} cycles, {:.3f} s host time, {:.1f} M "
             "lane-instructions/s\n",
             elf->symbolize(launch.entry), launch.entry, launch.threads, k.warp_instructions,
             k.lane_instructions, efficiency, out.cycles, host_s, lane_rate / 1e6);
  if (!out.finished) {
    fmt::print(stderr, "grugsim kernel: the kernel did not complete: the simulation ran out of "
                       "events before the interrupt\n");
    return STATUS_INCOMPLETE;
  }
  if (out.status & rdl::STATUS_FAULT_MASK) {
    const auto& fault = cluster.fault();
    fmt::print(stderr, "grugsim kernel: {}\n",
               fault ? fault->report.to_string()
                     : fmt::format("fault: FAULT_INFO {:#010x} at {:#010x}", out.fault_info,
                                   out.fault_pc));
    return STATUS_INCOMPLETE;
  }
  if (!(out.status & rdl::STATUS_DONE_MASK)) {
    fmt::print(stderr,
               "grugsim kernel: the kernel ended with STATUS {:#x}: neither DONE nor FAULT\n",
               out.status);
    return STATUS_INCOMPLETE;
  }
  return STATUS_OK;
}

} // namespace

void add_kernel_command(CLI::App& app, Action& action) {
  auto opts = std::make_shared<KernelOptions>();
  CLI::App* cmd = app.add_subcommand(
      "kernel", "Run a SIMT kernel image (linked at 0x80000000) on the SIMT cluster through its "
                "launch registers; exit 0 on completion, 3 with the fault report");
  cmd->add_option("file", opts->file, "Kernel ELF (firmware/simt/runtime/link.ld)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--entry", opts->entry,
                  "Kernel entry: a symbol (k_all_entry) or an address (default: the ELF entry)");
  cmd->add_option_function<std::string>(
         "--threads", [opts](const std::string& v) { opts->threads = v; },
         fmt::format("Threads to launch (THREAD_COUNT), 1 to {}",
                     simt::SimtCluster::MAX_LAUNCH_THREADS))
      ->required();
  cmd->add_option("--arg", opts->arg, "ARG_PTR (a0 of every thread): a symbol or an address");
  cmd->add_option("--load", opts->loads,
                  "Copy FILE into memory at ADDR (a number or a symbol) before the launch: "
                  "ADDR=FILE");
  cmd->add_option("--dump", opts->dumps,
                  "Write BYTES of memory at ADDR (a number or a symbol) to FILE after the run, "
                  "a fault's included: ADDR:BYTES=FILE");
  cmd->add_option_function<std::string>(
      "--mode", [opts](const std::string& v) { opts->flag_sets.push_back("platform.mode=" + v); },
      "functional or timed (config key platform.mode)");
  cmd->add_option_function<std::string>(
      "--max-instructions",
      [opts](const std::string& v) {
        opts->max_instructions.push_back(v);
        opts->flag_sets.push_back("simt.max_instructions=" + v);
      },
      "Warp instructions before a runaway fault (config key simt.max_instructions; 0: no limit)");
  cmd->add_option_function<std::string>(
      "--trace", [opts](const std::string& v) { opts->flag_sets.push_back("simt.trace=" + v); },
      "Write a warp-instruction trace to FILE: one line per issued warp instruction (config key "
      "simt.trace)");
  add_gdb_options(*cmd, opts->flag_sets);
  cmd->add_option("--config", opts->config_files, "JSON configuration file (repeatable)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", opts->sets, "Set a config key: --set simt.cores=4 (repeatable)");
  cmd->add_option("--stats", opts->stats_file, "Write statistics as JSON to FILE");
  cmd->callback([opts, &action] { action = [opts] { return run_kernel_command(*opts); }; });
}

} // namespace cli
