#include "models/host/elf_runner.h"

#include "models/host/mini_soc.h"
#include "tlm/log.h"

#include <chrono>
#include <ctime>

namespace host {

ElfRunResult run_elf(const ElfRunOptions& options) {
  auto elf = std::make_shared<cpu::ElfImage>(cpu::ElfImage::load_file(options.elf_path));
  elf->check_fits({{MiniSoc::DRAM_BASE, options.dram_bytes}});

  vp::StatGroup stats("host");
  MiniSoc soc("soc", options.dram_bytes, options.uart_out);
  HostCore::Params params;
  params.max_instructions = options.max_instructions;
  params.quantum = options.quantum;
  params.code_base = static_cast<uint32_t>(MiniSoc::DRAM_BASE);
  params.code_size = static_cast<uint32_t>(
      std::min<uint64_t>(options.dram_bytes, uint64_t{1} << 31) & ~uint64_t{0xfff});
  HostCore core("cpu0", params, &stats);
  core.bus.bind(soc.socket);
  soc.on_exit = [&core](int code) { core.request_exit(code); };
  core.load(elf);

  // sc_stop()'s "simulation stopped by user" note is not news here.
  sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  sc_core::sc_start();
  const auto t1 = std::chrono::steady_clock::now();
  const std::clock_t c1 = std::clock();

  ElfRunResult r;
  r.stop = core.stop_reason();
  r.exit_code = core.exit_code();
  r.fault = core.fault_report();
  if (r.stop == HostCore::Stop::RUNNING) {
    // The simulation ran out of events with the hart still running: asleep in wfi with
    // no interrupt source left.
    cpu::FaultReport f;
    f.kind = "deadlock";
    f.core = core.core_name();
    f.pc = core.hart().pc;
    f.where = elf->symbolize(f.pc);
    f.detail = "no more simulation events while the hart waits for an interrupt (wfi)";
    vp::log_error(core.name(), "{}", f.to_string());
    r.fault = f;
  }
  r.instructions = core.instructions();
  r.host_seconds = std::chrono::duration<double>(t1 - t0).count();
  r.cpu_seconds = static_cast<double>(c1 - c0) / CLOCKS_PER_SEC;
  r.uart_text = soc.uart_text();
  r.stats = stats.to_json();
  return r;
}

} // namespace host
