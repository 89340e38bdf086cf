#include "models/platform/irq_controller.h"

#include "models/platform/generated/irq_controller_regs.h"
#include "tlm/log.h"

#include <fmt/format.h>

#include <cctype>
#include <stdexcept>
#include <utility>

namespace platform {

namespace rdl = irq_controller_regs;

namespace {

/// Sources are RAW's one-bit fields, bits 0..n-1.
uint32_t source_mask_of(const vp::RegisterSpec& raw) {
  uint32_t mask = 0;
  for (size_t i = 0; i < raw.num_fields; ++i) {
    const vp::FieldSpec& f = raw.fields[i];
    if (f.width != 1)
      throw std::invalid_argument(fmt::format("{}: RAW field '{}' is {} bits wide; each source is "
                                              "one bit",
                                              rdl::BLOCK.name, f.name, f.width));
    mask |= f.mask();
  }
  if (mask == 0 || (mask & (mask + 1)) != 0)
    throw std::invalid_argument(fmt::format(
        "{}: RAW fields 0x{:x} must be sources 0..n-1 without gaps", rdl::BLOCK.name, mask));
  return mask;
}

uint32_t count_bits(uint32_t mask) {
  uint32_t n = 0;
  for (; mask != 0; mask &= mask - 1)
    ++n;
  return n;
}

std::string lower_case(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

} // namespace

IrqControllerParams IrqControllerParams::from_config(vp::Config& config,
                                                     const sc_core::sc_time& cycle) {
  IrqControllerParams p;
  p.cycle = cycle;
  p.register_latency = vp::Device::register_latency_key(config, "irq_controller.register_latency",
                                                        p.register_latency, "interrupt-controller");
  return p;
}

IrqController::IrqController(const sc_core::sc_module_name& name, const IrqControllerParams& params,
                             vp::StatGroup* stats_parent)
    : vp::Device(name, rdl::BLOCK, params.cycle, params.register_latency, stats_parent),
      m_num_sources(count_bits(source_mask_of(rdl::REGISTERS[rdl::RAW_INDEX]))),
      m_source_mask(source_mask_of(rdl::REGISTERS[rdl::RAW_INDEX])),
      irq_in("irq_in", m_num_sources), irq("irq") {
  for (size_t index : {rdl::PENDING_INDEX, rdl::ENABLE_INDEX, rdl::ACK_INDEX}) {
    const vp::Register& r = regs.reg(index);
    if (r.defined_mask() != m_source_mask)
      throw std::invalid_argument(fmt::format("{}: register {} has fields 0x{:x}, RAW 0x{:x}: "
                                              "every register needs one bit per source",
                                              this->name(), r.name(), r.defined_mask(),
                                              m_source_mask));
  }
  m_source_names.resize(m_num_sources);
  const vp::RegisterSpec& raw = rdl::REGISTERS[rdl::RAW_INDEX];
  for (size_t i = 0; i < raw.num_fields; ++i)
    m_source_names[raw.fields[i].lsb] = raw.fields[i].name;

  m_stat_assertions =
      &stats().counter("assertions", "count", "rising edges of the core's interrupt output");
  for (uint32_t s = 0; s < m_num_sources; ++s) {
    vp::StatGroup& g = stats().child(lower_case(m_source_names[s]));
    m_source_stats.push_back(
        {&g.counter("requests", "count", "rising edges of the source line (requests latched)"),
         &g.counter("acks", "count", "acknowledges of a pending request")});
  }

  // Levels and requests are read at the reader's simulated time, and ENABLE/ACK act at the
  // writer's, so sources driven by other processes are seen in time order.
  regs.reg(rdl::RAW_INDEX).sync_on_read();
  regs.reg(rdl::PENDING_INDEX).sync_on_read();
  regs.reg(rdl::ENABLE_INDEX).sync_on_write().on_write(this, &IrqController::write_enable);
  regs.reg(rdl::ACK_INDEX).sync_on_write().on_write(this, &IrqController::write_ack);

  SC_HAS_PROCESS(IrqController);
  SC_METHOD(drive_output);
  sensitive << m_drive_event;
}

uint32_t IrqController::check_source(uint32_t source) const {
  if (source >= m_num_sources)
    throw std::invalid_argument(fmt::format("{}: interrupt source {} does not exist (sources "
                                            "0..{})",
                                            name(), source, m_num_sources - 1));
  return 1u << source;
}

const std::string& IrqController::source_name(uint32_t source) const {
  check_source(source);
  return m_source_names[source];
}

void IrqController::set_source(uint32_t source, bool level) {
  const uint32_t bit = check_source(source);
  const bool was_high = (m_lines & bit) != 0;
  if (was_high == level)
    return;
  m_lines = level ? (m_lines | bit) : (m_lines & ~bit);
  regs.reg(rdl::RAW_INDEX).set(m_lines);
  if (level) {
    regs.reg(rdl::PENDING_INDEX).set_bits(bit);
    ++*m_source_stats[source].requests;
    vp::log_debug(name(), "source {} ({}) raised", source, m_source_names[source]);
  }
  update_level();
}

void IrqController::write_enable(uint32_t, uint32_t) {
  update_level();
}

void IrqController::write_ack(uint32_t, uint32_t new_value) {
  vp::Register& pending = regs.reg(rdl::PENDING_INDEX);
  const uint32_t acked = new_value & pending.get();
  for (uint32_t s = 0; s < m_num_sources; ++s)
    if (acked & (1u << s))
      ++*m_source_stats[s].acks;
  // A line still high is latched again at once.
  pending.clear_bits(acked & ~m_lines);
  update_level();
}

void IrqController::update_level() {
  const bool level = (pending() & enabled()) != 0;
  if (level == m_level)
    return;
  m_level = level;
  if (level)
    ++*m_stat_assertions;
  for (const LevelListener& listener : m_listeners)
    listener(level);
  // Immediate inside a process: the port follows at the end of this delta.
  if (sc_core::sc_get_current_process_handle().valid())
    m_drive_event.notify();
  else if (sc_core::sc_is_running())
    m_drive_event.notify(sc_core::SC_ZERO_TIME);
}

void IrqController::drive_output() {
  if (irq.size() > 0)
    irq->write(m_level);
}

void IrqController::on_level_change(LevelListener listener) {
  m_listeners.push_back(std::move(listener));
}

uint32_t IrqController::raw() const {
  return regs.find(rdl::RAW_OFFSET)->get();
}

uint32_t IrqController::pending() const {
  return regs.find(rdl::PENDING_OFFSET)->get();
}

uint32_t IrqController::enabled() const {
  return regs.find(rdl::ENABLE_OFFSET)->get();
}

void IrqController::end_of_elaboration() {
  for (uint32_t s = 0; s < m_num_sources; ++s) {
    SourcePort& port = irq_in[s];
    if (port.size() == 0)
      continue;
    sc_core::sc_spawn_options opts;
    opts.spawn_method();
    opts.set_sensitivity(&port->value_changed_event());
    opts.dont_initialize();
    sc_core::sc_spawn([this, s, &port] { set_source(s, port->read()); },
                      sc_core::sc_gen_unique_name("irq_in"), &opts);
  }
}

void IrqController::start_of_simulation() {
  for (uint32_t s = 0; s < m_num_sources; ++s)
    if (irq_in[s].size() > 0)
      set_source(s, irq_in[s]->read());
}

void IrqController::reset() {
  regs.reset();
  regs.reg(rdl::RAW_INDEX).set(m_lines);
  regs.reg(rdl::PENDING_INDEX).set(m_lines);
  update_level();
}

} // namespace platform
