#include "models/platform/platform.h"

#include "firmware/include/platform_map.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace platform {

namespace {
/// The host core's GrUG requests are numbered after the SIMT cores' (grug.instances=per_core
/// gives every requesting core its own pipeline).
host::HostCore::Params host_params(vp::Config& config, const sc_core::sc_time& cycle,
                                   const simt::SimtDeviceParams& simt) {
  host::HostCore::Params p = host::HostCore::Params::from_config(config, cycle);
  p.accel_source = simt.cluster.cores + p.hart_id;
  return p;
}

/// The comma-separated items of `list` (empty items dropped, spaces trimmed).
std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    std::string item = list.substr(start, comma - start);
    const size_t first = item.find_first_not_of(' ');
    const size_t last = item.find_last_not_of(' ');
    if (first != std::string::npos)
      out.push_back(item.substr(first, last - first + 1));
    start = comma + 1;
  }
  return out;
}

/// A decimal or 0x hexadecimal address of config key `key`.
uint64_t parse_address(const std::string& key, const std::string& text) {
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  const std::string digits = hex ? text.substr(2) : text;
  const bool ok = !digits.empty() && std::all_of(digits.begin(), digits.end(), [hex](char c) {
    return hex ? std::isxdigit(static_cast<unsigned char>(c)) != 0
               : std::isdigit(static_cast<unsigned char>(c)) != 0;
  });
  if (!ok || digits.size() > (hex ? 16u : 20u))
    throw vp::ConfigError(fmt::format(
        "config key '{}': '{}' is not an address (decimal or 0x hexadecimal)", key, text));
  try {
    return std::stoull(digits, nullptr, hex ? 16 : 10);
  } catch (const std::exception&) {
    throw vp::ConfigError(fmt::format("config key '{}': '{}' is out of range", key, text));
  }
}

/// Global memory spans the memory map's DRAM window unless configured smaller.
vp::Memory::Params dram_defaults() {
  vp::Memory::Params p;
  p.size = PLATFORM_DRAM_SIZE;
  return p;
}
} // namespace

std::vector<std::pair<std::string, vp::TrafficGenerator::Params>>
traffic_from_config(vp::Config& config, const sc_core::sc_time& cycle) {
  const std::string list = config.get<std::string>(
      "traffic.generators", "",
      "comma-separated names of traffic generators on the bus, each set by traffic.<name>.*");
  vp::TrafficGenerator::Params d;
  d.cycle = cycle;
  d.quantum_cycles = config.get<uint64_t>("traffic.quantum_cycles", d.quantum_cycles,
                                          "cycles a traffic generator runs ahead of SystemC time");
  constexpr uint64_t WINDOW = uint64_t{64} << 20;
  d.base = uint64_t{PLATFORM_DRAM_BASE} + PLATFORM_DRAM_SIZE - WINDOW;
  d.size = WINDOW;
  std::vector<std::pair<std::string, vp::TrafficGenerator::Params>> out;
  for (size_t start = 0; start < list.size();) {
    const size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    start = comma + 1;
    const bool valid = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
    });
    if (!valid)
      throw vp::ConfigError(fmt::format("config key 'traffic.generators': '{}' is not a name "
                                        "(letters, digits and '_', separated by commas)",
                                        name));
    for (const auto& [other, p] : out)
      if (other == name)
        throw vp::ConfigError(
            fmt::format("config key 'traffic.generators': '{}' is named twice", name));
    out.emplace_back(name, vp::TrafficGenerator::params_from(config, "traffic." + name, d));
  }
  return out;
}

PlatformParams PlatformParams::from_config(vp::Config& config) {
  PlatformParams p;
  const double period_ns =
      config.get<double>("clock.period_ns", 1.0, "Clock period of the platform in ns (1 GHz)");
  if (!(period_ns > 0) || !std::isfinite(period_ns))
    throw vp::ConfigError(
        fmt::format("config key 'clock.period_ns': expected a positive period, got {}", period_ns));
  p.cycle = sc_core::sc_time(period_ns, sc_core::SC_NS);
  p.timed = config.get_enum("platform.mode", "functional", {"functional", "timed"},
                            "functional: no timing, DMI, as fast as possible; timed: loosely "
                            "timed with bus and memory contention") == "timed";
  p.trace_file = config.get<std::string>(
      "trace.file", "",
      "Perfetto/Chrome JSON trace to write (gzip-compressed when the name ends in .gz); empty: "
      "no trace");
  const uint64_t cycle_ps = static_cast<uint64_t>(std::llround(period_ns * 1000.0));
  const uint64_t start = config.get<uint64_t>(
      "trace.start_cycle", 0, "trace: drop the events that start before this cycle");
  const uint64_t stop = config.get<uint64_t>(
      "trace.stop_cycle", 0, "trace: drop the events that start at or after this cycle; 0: none");
  if (stop != 0 && stop <= start)
    throw vp::ConfigError(fmt::format(
        "config key 'trace.stop_cycle': {} is not after trace.start_cycle {}", stop, start));
  p.trace_filter.start_ps = start * cycle_ps;
  p.trace_filter.stop_ps = stop ? stop * cycle_ps : ~uint64_t{0};
  p.trace_filter.initiators = split_list(config.get<std::string>(
      "trace.initiators", "",
      "trace: comma-separated initiators whose events are kept, by name or dotted prefix "
      "(host, simt.core0, grug); empty: all"));
  for (const std::string& range : split_list(config.get<std::string>(
           "trace.address_ranges", "",
           "trace: comma-separated bus address ranges FIRST-END (END excluded; decimal or 0x "
           "hex) whose transactions are kept; empty: all"))) {
    const size_t dash = range.find('-');
    if (dash == std::string::npos)
      throw vp::ConfigError(
          fmt::format("config key 'trace.address_ranges': '{}' is not a range FIRST-END", range));
    const uint64_t first = parse_address("trace.address_ranges", range.substr(0, dash));
    const uint64_t end = parse_address("trace.address_ranges", range.substr(dash + 1));
    if (end <= first)
      throw vp::ConfigError(
          fmt::format("config key 'trace.address_ranges': '{}' is empty (END <= FIRST)", range));
    p.trace_filter.ranges.emplace_back(first, end);
  }
  const std::vector<std::string> sources = split_list(config.get<std::string>(
      "trace.sources", "bus,memory,grug,simt",
      "trace: comma-separated sources of events: bus (grants per initiator), memory (module "
      "reservations), grug (pipeline beats and line fetches), simt (kernels and stalls per "
      "core)"));
  p.trace_bus = p.trace_memory = p.trace_grug = p.trace_simt = false;
  for (const std::string& src : sources) {
    if (src == "bus")
      p.trace_bus = true;
    else if (src == "memory")
      p.trace_memory = true;
    else if (src == "grug")
      p.trace_grug = true;
    else if (src == "simt")
      p.trace_simt = true;
    else
      throw vp::ConfigError(fmt::format(
          "config key 'trace.sources': '{}' is not a source (bus, memory, grug, simt)", src));
  }
  p.trace_simt_stall_cycles = config.get<uint64_t>(
      "trace.simt_stall_cycles", p.trace_simt_stall_cycles,
      "trace, timed mode: a SIMT core's issue-port idle gap of at least this many cycles is a "
      "stall event");
  if (p.trace_simt_stall_cycles == 0)
    throw vp::ConfigError("config key 'trace.simt_stall_cycles': must be at least 1");

  for (const std::string& block : split_list(config.get<std::string>(
           "log.registers", "",
           "register-access log: comma-separated blocks (sim_control, uart, irq_controller, "
           "simt, grug) or all; empty: off"))) {
    if (block == "all") {
      p.log_registers = register_blocks();
      continue;
    }
    if (std::find(register_blocks().begin(), register_blocks().end(), block) ==
        register_blocks().end())
      throw vp::ConfigError(fmt::format("config key 'log.registers': '{}' is not a block (one of: "
                                        "sim_control, uart, irq_controller, simt, grug, all)",
                                        block));
    if (std::find(p.log_registers.begin(), p.log_registers.end(), block) == p.log_registers.end())
      p.log_registers.push_back(block);
  }
  p.log_registers_file = config.get<std::string>(
      "log.registers_file", "",
      "file of the register-access log; empty: registers.log in the command's output folder "
      "(grugsim run --out), required for a command without one");
  return p;
}

const std::vector<std::string>& register_blocks() {
  static const std::vector<std::string> blocks = {"sim_control", "uart", "irq_controller", "simt",
                                                  "grug"};
  return blocks;
}

Platform::Platform(const sc_core::sc_module_name& name, vp::Config& config, vp::StatGroup& stats,
                   const std::string& output_dir)
    : sc_module(name), m_params(PlatformParams::from_config(config)),
      bus("bus", vp::Router::params_from(config, "bus", m_params.cycle), &stats),
      dram("memory", vp::Memory::params_from(config, "memory", m_params.cycle, dram_defaults()),
           &stats),
      sim_control("sim_control", SimControlParams::from_config(config, m_params.cycle), &stats),
      uart("uart", UartParams::from_config(config, m_params.cycle), &stats),
      irq_controller("irq_controller", IrqControllerParams::from_config(config, m_params.cycle),
                     &stats),
      grug("grug", grug::GrugUnitParams::from_config(config, m_params.cycle), &stats),
      simt_params(simt::SimtDeviceParams::from_config(config, m_params.cycle, m_params.timed)),
      simt("simt", simt_params, &stats),
      host("host", host_params(config, m_params.cycle, simt_params), &stats),
      m_gdb_threads(simt.cluster()) {
  if (dram.params().size > PLATFORM_DRAM_SIZE)
    throw vp::ConfigError(fmt::format(
        "config key 'memory.size_bytes': {} bytes do not fit the {} bytes of the memory map",
        dram.params().size, uint64_t{PLATFORM_DRAM_SIZE}));

  // Address map (firmware/include/platform_map.h).
  bus.map("sim_control", PLATFORM_SIM_CONTROL_BASE, PLATFORM_MMIO_BLOCK_SIZE, sim_control.in);
  bus.map("uart", PLATFORM_UART_BASE, PLATFORM_MMIO_BLOCK_SIZE, uart.in);
  bus.map("irq_controller", PLATFORM_IRQ_CONTROLLER_BASE, PLATFORM_MMIO_BLOCK_SIZE,
          irq_controller.in);
  bus.map("simt_regs", PLATFORM_SIMT_CONTROL_BASE, PLATFORM_MMIO_BLOCK_SIZE, simt.in);
  bus.map("grug_regs", PLATFORM_GRUG_REGS_BASE, PLATFORM_MMIO_BLOCK_SIZE, grug.in);
  bus.map("dram", PLATFORM_DRAM_BASE, dram.params().size, dram.in);
  // Functional mode: the lanes' DMI traffic still counts in memory.regions.* / module<i>.*.
  simt.account_dmi_to(dram, PLATFORM_DRAM_BASE);

  // Initiators.
  host.bus.bind(bus.initiator_socket("host"));
  simt.bus.bind(bus.initiator_socket("simt"));
  grug.out.bind(bus.initiator_socket("grug"));
  host.grug_port.bind(grug.trav_in);
  simt.trav_out.bind(grug.trav_in);

  // Interrupts: device lines into the controller, its level into mip.MEIP at once (so an
  // ACK is seen before the core's next instruction).
  grug.irq.bind(m_grug_irq);
  irq_controller.irq_in[PLATFORM_IRQ_GRUG].bind(m_grug_irq);
  simt.irq.bind(m_simt_irq);
  irq_controller.irq_in[PLATFORM_IRQ_SIMT].bind(m_simt_irq);
  irq_controller.on_level_change([this](bool level) { host.set_irq(level); });

  host.set_gdb_threads(&m_gdb_threads);

  // One place ends a run: the EXIT register (and the core's own tohost/fault stops).
  sim_control.on_exit(
      [this](uint32_t code, const std::string&) { host.request_exit(static_cast<int>(code)); });

  // Traffic generators: further initiators, "traffic.<name>" on the bus and in the stats.
  for (auto& [gen_name, gen_params] : traffic_from_config(config, m_params.cycle)) {
    m_traffic.push_back(std::make_unique<vp::TrafficGenerator>(
        ("traffic_" + gen_name).c_str(), gen_params, &stats, "traffic." + gen_name));
    m_traffic.back()->out.bind(bus.initiator_socket("traffic." + gen_name));
  }
  check_traffic_window("simt_stacks", PLATFORM_SIMT_STACK_BASE, PLATFORM_SIMT_STACK_SIZE);

  bus.set_timed(m_params.timed);
  dram.set_timed(m_params.timed);
  if (!m_params.trace_file.empty()) {
    m_trace = std::make_unique<vp::Trace>(m_params.trace_file, m_params.trace_filter);
    if (m_params.trace_bus)
      bus.set_trace(m_trace.get());
    if (m_params.trace_memory)
      dram.set_trace(m_trace.get(), PLATFORM_DRAM_BASE);
    if (m_params.trace_grug)
      grug.set_trace(m_trace.get());
    if (m_params.trace_simt)
      simt.set_trace(m_trace.get(), m_params.trace_simt_stall_cycles);
  }
  if (!m_params.log_registers.empty()) {
    std::string file = m_params.log_registers_file;
    if (file.empty()) {
      if (output_dir.empty())
        throw vp::ConfigError("config key 'log.registers_file': required with log.registers "
                              "for a command without an output folder");
      std::filesystem::create_directories(output_dir);
      file = (std::filesystem::path(output_dir) / "registers.log").string();
    }
    m_register_log = std::make_unique<vp::RegisterLog>("log.registers_file", file, m_params.cycle,
                                                       m_trace.get());
    const struct {
      const char* name;
      vp::RegisterBank& bank;
      uint64_t base;
    } blocks[] = {{"sim_control", sim_control.regs, PLATFORM_SIM_CONTROL_BASE},
                  {"uart", uart.regs, PLATFORM_UART_BASE},
                  {"irq_controller", irq_controller.regs, PLATFORM_IRQ_CONTROLLER_BASE},
                  {"simt", simt.regs, PLATFORM_SIMT_CONTROL_BASE},
                  {"grug", grug.regs, PLATFORM_GRUG_REGS_BASE}};
    for (const auto& b : blocks)
      if (std::find(m_params.log_registers.begin(), m_params.log_registers.end(), b.name) !=
          m_params.log_registers.end())
        m_register_log->attach(b.bank, b.name, b.base);
  }
}

void Platform::check_traffic_window(const std::string& name, uint64_t address,
                                    uint64_t size) const {
  for (const auto& g : m_traffic) {
    const vp::TrafficGenerator::Params& p = g->params();
    if (p.read_fraction < 1.0 && p.base < address + size && address < p.base + p.size)
      throw vp::ConfigError(fmt::format(
          "traffic generator '{}' writes into [{:#x}, {:#x}), which overlaps region '{}' "
          "[{:#x}, {:#x}): move its window (traffic.<name>.base, .size_bytes) or make it read "
          "only (.read_fraction=1)",
          g->basename(), p.base, p.base + p.size, name, address, address + size));
  }
}

void Platform::load_host_program(std::shared_ptr<const cpu::ElfImage> elf) {
  elf->check_fits({{PLATFORM_DRAM_BASE, dram.params().size}});
  for (const cpu::ElfImage::Segment& s : elf->segments())
    check_traffic_window(fmt::format("program segment at {:#x}", s.addr), s.addr,
                         std::max<uint64_t>(s.mem_size, 1));
  // The runtime's heap and stack lie after the segments, up to __stack_top (firmware/runtime).
  if (const auto top = elf->symbol_address("__stack_top"); top && !elf->segments().empty()) {
    uint64_t low = *top;
    for (const cpu::ElfImage::Segment& s : elf->segments())
      low = std::min<uint64_t>(low, s.addr);
    check_traffic_window("program memory up to __stack_top", low, *top - low);
  }
  simt.load_image(elf); // kernels linked into the host program; launched through registers
  host.load(std::move(elf));
}

void Platform::load_region(const std::string& name, uint64_t address, const void* data,
                           uint64_t size) {
  if (address < PLATFORM_DRAM_BASE)
    throw std::out_of_range(fmt::format("region '{}' at {:#x} lies below global memory ({:#x})",
                                        name, address, uint64_t{PLATFORM_DRAM_BASE}));
  const uint64_t offset = address - PLATFORM_DRAM_BASE;
  check_traffic_window(name, address, size);
  if (data)
    dram.write(offset, data, size);
  dram.label_region(name, offset, size);
}

void Platform::load_region(const std::string& name, uint64_t address,
                           const std::shared_ptr<const std::vector<uint8_t>>& data) {
  const uint64_t size = data->size();
  load_region(name, address, nullptr, size); // checks and labels the range
  dram.share(address - PLATFORM_DRAM_BASE, size, data->data(), data);
}

} // namespace platform
