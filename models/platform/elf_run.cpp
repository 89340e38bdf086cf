#include "models/platform/elf_run.h"

#include "firmware/include/platform_map.h"
#include "models/platform/platform.h"
#include "tlm/log.h"
#include "tlm/simulate.h"
#include "tlm/stats.h"

#include <fmt/format.h>

#include <chrono>
#include <ctime>
#include <memory>
#include <stdexcept>

namespace platform {

cpu::FaultReport deadlock_report(host::HostCore& core, const cpu::ElfImage& elf) {
  cpu::FaultReport f;
  f.kind = "deadlock";
  f.core = core.core_name();
  f.pc = core.hart().pc;
  f.where = elf.symbolize(f.pc);
  f.detail = "no more simulation events while the hart waits for an interrupt (wfi)";
  vp::log_error(core.name(), "{}", f.to_string());
  return f;
}

ElfRunResult run_elf(ElfRunOptions& options) {
  auto elf = std::make_shared<cpu::ElfImage>(cpu::ElfImage::load_file(options.elf_path));

  vp::StatGroup stats("");
  Platform soc("platform", options.config, stats);
  options.config.check_unused();
  const uint64_t dram_end = uint64_t{PLATFORM_DRAM_BASE} + soc.dram.params().size;
  for (const MemoryRange& d : options.dumps)
    if (d.address < PLATFORM_DRAM_BASE || uint64_t{d.address} + d.size > dram_end)
      throw std::invalid_argument(fmt::format(
          "memory dump [{:#x}, {:#x}) of {} is not inside global memory [{:#x}, {:#x})", d.address,
          uint64_t{d.address} + d.size, options.elf_path, PLATFORM_DRAM_BASE, dram_end));
  soc.load_host_program(elf);

  // sc_stop()'s "simulation stopped by user" note is not news here.
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  vp::simulate();
  const auto t1 = std::chrono::steady_clock::now();
  const std::clock_t c1 = std::clock();
  soc.uart.flush();

  ElfRunResult r;
  host::HostCore& core = soc.host;
  r.stop = core.stop_reason();
  r.exit_code = core.exit_code();
  r.fault = core.fault_report();
  if (r.stop == host::HostCore::Stop::RUNNING)
    r.fault = deadlock_report(core, *elf);
  r.instructions = core.instructions();
  r.host_seconds = std::chrono::duration<double>(t1 - t0).count();
  r.cpu_seconds = static_cast<double>(c1 - c0) / CLOCKS_PER_SEC;
  r.uart_text = soc.uart.output();
  vp::StatGroup& sim = stats.child("sim");
  sim.scalar("host_seconds", "s", "host wall-clock time of the simulation").set(r.host_seconds);
  sim.scalar("mips", "MIPS", "simulated instructions per host second / 1e6").set(r.mips());
  r.stats = stats.to_json();
  r.config = options.config.effective();
  for (const MemoryRange& d : options.dumps) {
    r.dumps.emplace_back(d.size);
    soc.dram.read(d.address - PLATFORM_DRAM_BASE, r.dumps.back().data(), d.size);
  }
  return r;
}

} // namespace platform
