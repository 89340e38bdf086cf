#include "models/simt/simt_device.h"

#include "models/simt/generated/simt_regs.h"
#include "tlm/log.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace simt {

namespace rdl = simt_regs;

SimtDeviceParams SimtDeviceParams::from_config(vp::Config& config, const sc_core::sc_time& cycle,
                                               bool timed) {
  SimtDeviceParams p;
  p.cluster = SimtParams::from_config(config);
  p.cluster.timed = timed;
  p.timing = TimingParams::from_config(config, p.cluster.issue_cycles());
  p.cycle = cycle;
  p.quantum_instructions = config.get<uint64_t>(
      "simt.quantum_instructions", p.quantum_instructions,
      "warp instructions the cluster runs between synchronisations with simulated time");
  if (p.quantum_instructions == 0)
    throw vp::ConfigError("simt.quantum_instructions: must be at least 1");
  p.quantum_cycles = config.get<uint64_t>(
      "simt.quantum_cycles", p.quantum_cycles,
      "timed mode: kernel cycles every core runs between synchronisations with simulated time "
      "(1: all cores in lockstep, cycle by cycle, the reference)");
  if (p.quantum_cycles == 0)
    throw vp::ConfigError("simt.quantum_cycles: must be at least 1");
  p.register_latency = vp::Device::register_latency_key(config, "simt.register_latency",
                                                        p.register_latency, "SIMT control");
  return p;
}

SimtDevice::SimtDevice(const sc_core::sc_module_name& name, const SimtDeviceParams& params,
                       vp::StatGroup* stats_parent)
    : vp::Device(name, rdl::BLOCK, params.cycle, params.register_latency, stats_parent),
      m_params(params), bus("bus"), trav_out("trav_out") {
  if (params.cycle.value() == 0)
    throw std::invalid_argument(fmt::format(
        "simt device '{}': the cycle must be longer than the time resolution", this->name()));
  m_clock = vp::CycleClock(params.cycle);
  m_cycle_ps = static_cast<uint64_t>(std::llround(params.cycle.to_seconds() * 1e12));
  m_stat_cycles = &stats().counter("busy_cycles", "cycles", "cycles with a kernel running");
  for (uint32_t c = 0; c < params.cluster.cores; ++c)
    m_core_tags.push_back(
        std::make_unique<vp::InitiatorTag>(fmt::format("{}.core{}", basename(), c)));
  m_source_tag = m_core_tags.empty() ? nullptr : m_core_tags.front().get();
  GlobalMemory& memory = *this;
  m_cluster = std::make_unique<SimtCluster>(m_params.cluster, memory, &stats(), m_params.timing);
  bus.register_invalidate_direct_mem_ptr(this, &SimtDevice::invalidate_direct_mem_ptr);

  regs.reg(rdl::CTRL_INDEX).on_write(this, &SimtDevice::write_ctrl);
  regs.reg(rdl::STATUS_INDEX).sync_on_read();
  regs.reg(rdl::IRQ_ENABLE_INDEX).on_write(this, &SimtDevice::update_irq);
  regs.reg(rdl::IRQ_STATUS_INDEX).on_write(this, &SimtDevice::update_irq);
  reset();
  SC_THREAD(run);
  SC_METHOD(drive_irq);
  sensitive << m_irq_update;
}

void SimtDevice::reset() {
  regs.reset();
  const SimtParams& c = m_params.cluster;
  regs.reg(rdl::NUM_CORES_INDEX).set(c.cores);
  regs.reg(rdl::NUM_WARPS_INDEX).set(c.warps_per_core);
  regs.reg(rdl::WARP_SIZE_INDEX).set(c.warp_size);
  regs.reg(rdl::NUM_LANES_INDEX).set(c.lanes);
  m_cluster->abort();
  if (m_grug)
    m_grug->reset();
  m_launch_pending = false;
  update_irq();
}

void SimtDevice::set_trace(vp::Trace* trace, uint64_t stall_cycles) {
  m_trace = trace;
  m_core_tracks.clear();
  std::vector<const vp::InitiatorTag*> tags;
  if (trace)
    for (uint32_t c = 0; c < m_params.cluster.cores; ++c) {
      m_core_tracks.push_back(trace->track(basename(), fmt::format("core{}", c)));
      tags.push_back(m_core_tags[c].get());
    }
  m_cluster->set_event_trace(m_params.cluster.timed ? trace : nullptr, m_core_tracks,
                             std::move(tags), stall_cycles, m_cycle_ps);
}

void SimtDevice::load_image(std::shared_ptr<const cpu::ElfImage> image) {
  m_cluster->load_image(std::move(image));
}

void SimtDevice::write_ctrl(uint32_t, uint32_t new_value) {
  if (!(new_value & rdl::CTRL_START_MASK))
    return;
  vp::Register& status = regs.reg(rdl::STATUS_INDEX);
  if (status.get() & rdl::STATUS_BUSY_MASK) {
    vp::log_warning(name(), "CTRL.START while a kernel is running: ignored");
    return;
  }
  status.set(rdl::STATUS_BUSY_MASK);
  m_launch_pending = true;
  m_start.notify(sc_core::SC_ZERO_TIME);
}

void SimtDevice::update_irq(uint32_t, uint32_t) {
  m_irq_update.notify(sc_core::SC_ZERO_TIME);
}

void SimtDevice::drive_irq() {
  const bool level =
      (regs.reg(rdl::IRQ_STATUS_INDEX).get() & regs.reg(rdl::IRQ_ENABLE_INDEX).get()) != 0;
  if (irq.size())
    irq->write(level);
}

void SimtDevice::run() {
  const SimtParams& c = m_params.cluster;
  for (;;) {
    if (!m_launch_pending)
      sc_core::wait(m_start);
    m_launch_pending = false;
    m_kernel_start = sc_core::sc_time_stamp();
    m_kernel_start_cycle = m_clock.cycles(m_kernel_start.value());
    m_kernel_aligned = m_kernel_start_cycle * m_clock.cycle_ticks() == m_kernel_start.value();
    if (m_grug)
      m_grug->set_kernel_start(m_kernel_start, c.timed);
    if (m_trace)
      m_cluster->set_trace_origin(
          static_cast<uint64_t>(std::llround(m_kernel_start.to_seconds() * 1e12)));
    m_cluster->launch(regs.reg(rdl::ENTRY_PC_INDEX).get(), regs.reg(rdl::ARG_PTR_INDEX).get(),
                      regs.reg(rdl::THREAD_COUNT_INDEX).get());
    uint64_t waited = 0; // kernel cycles already spent in simulated time
    while (m_cluster->busy()) {
      uint64_t to;
      if (c.timed) {
        // Every core runs to the quantum's end; then simulated time catches up with them.
        const uint64_t target = waited + m_params.quantum_cycles;
        m_cluster->run_until(target);
        to = m_cluster->busy() ? target : std::max(waited, m_cluster->kernel_cycles());
      } else {
        const uint64_t issued = m_cluster->run(m_params.quantum_instructions);
        to = std::max(waited, m_cluster->kernel_cycles());
        if (to == waited && !issued && m_cluster->busy())
          ++to; // no progress: let time pass
      }
      if (to > waited) {
        *m_stat_cycles += to - waited;
        sc_core::wait(m_params.cycle * static_cast<double>(to - waited));
        waited = to;
      }
    }
    finish();
  }
}

void SimtDevice::finish() {
  if (m_trace) {
    const uint64_t start = static_cast<uint64_t>(std::llround(m_kernel_start.to_seconds() * 1e12));
    const uint32_t entry = regs.reg(rdl::ENTRY_PC_INDEX).get();
    const std::string name = "kernel " + m_cluster->entry_name(entry);
    const std::string args =
        fmt::format("\"entry\":\"0x{:08x}\",\"threads\":{},\"state\":\"{}\"", entry,
                    m_cluster->kernel().threads,
                    m_cluster->state() == SimtCluster::State::FAULT ? "fault" : "done");
    for (uint32_t c = 0; c < m_core_tracks.size(); ++c)
      if (m_trace->wants(start, m_core_tags[c].get()))
        m_trace->slice(m_core_tracks[c], name, start, m_cluster->core_cycles(c) * m_cycle_ps,
                       m_core_tags[c].get(), args);
  }
  vp::Register& status = regs.reg(rdl::STATUS_INDEX);
  vp::Register& irq_status = regs.reg(rdl::IRQ_STATUS_INDEX);
  if (m_cluster->state() == SimtCluster::State::FAULT && m_cluster->fault()) {
    const SimtCluster::Fault& f = *m_cluster->fault();
    regs.reg(rdl::FAULT_INFO_INDEX)
        .set((f.cause << rdl::FAULT_INFO_CAUSE_LSB) |
             ((f.lane & 0xff) << rdl::FAULT_INFO_LANE_LSB) |
             ((f.warp & 0xff) << rdl::FAULT_INFO_WARP_LSB) |
             ((f.core & 0xff) << rdl::FAULT_INFO_CORE_LSB));
    regs.reg(rdl::FAULT_PC_INDEX).set(f.pc);
    status.set(rdl::STATUS_FAULT_MASK);
    irq_status.set_bits(rdl::IRQ_STATUS_FAULT_MASK);
  } else if (m_cluster->state() == SimtCluster::State::DONE) {
    regs.reg(rdl::FAULT_INFO_INDEX).set(0);
    status.set(rdl::STATUS_DONE_MASK);
    irq_status.set_bits(rdl::IRQ_STATUS_DONE_MASK);
  } else {
    status.set(0); // abandoned by a reset
  }
  update_irq();
}

uint8_t* SimtDevice::dmi_page(uint32_t page_addr) {
  tlm::tlm_generic_payload gp;
  tlm::tlm_dmi dmi;
  gp.set_command(tlm::TLM_READ_COMMAND);
  gp.set_address(page_addr);
  gp.set_data_length(4);
  if (!bus->get_direct_mem_ptr(gp, dmi))
    return nullptr;
  const uint64_t last = uint64_t{page_addr} + (1u << PAGE_BITS) - 1;
  if (!dmi.is_read_write_allowed() || dmi.get_start_address() > page_addr ||
      dmi.get_end_address() < last)
    return nullptr;
  return dmi.get_dmi_ptr() + (page_addr - dmi.get_start_address());
}

cpu::MemStatus SimtDevice::access(uint32_t addr, void* data, unsigned size, bool is_write,
                                  AccessError& error) {
  tlm::tlm_generic_payload gp;
  gp.set_command(is_write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
  gp.set_address(addr);
  gp.set_data_ptr(static_cast<unsigned char*>(data));
  gp.set_data_length(size);
  gp.set_streaming_width(size);
  gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  vp::InitiatorTag::Scope who(gp, m_source_tag);
  bus->b_transport(gp, delay);
  if (gp.is_response_error()) {
    error.bus_error = gp.get_response_status() != tlm::TLM_ADDRESS_ERROR_RESPONSE;
    error.text = fmt::format("{:#010x}: {}", addr, gp.get_response_string());
    return cpu::MemStatus::FAULT;
  }
  return cpu::MemStatus::OK;
}

bool SimtDevice::fetch_word(uint32_t addr, uint32_t& word) {
  tlm::tlm_generic_payload gp;
  gp.set_command(tlm::TLM_READ_COMMAND);
  gp.set_address(addr);
  gp.set_data_ptr(reinterpret_cast<unsigned char*>(&word));
  gp.set_data_length(4);
  gp.set_streaming_width(4);
  gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
  return bus->transport_dbg(gp) == 4 && !gp.is_response_error();
}

cpu::MemStatus SimtDevice::transaction(uint32_t addr, uint8_t* data, const uint8_t* byte_enable,
                                       unsigned size, bool is_write, uint64_t cycle, uint64_t& done,
                                       AccessError& error) {
  tlm::tlm_generic_payload& gp = m_tx; // reused: constructing a payload allocates
  gp.set_command(is_write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND);
  gp.set_address(addr);
  gp.set_data_ptr(data);
  gp.set_data_length(size);
  gp.set_streaming_width(size);
  gp.set_byte_enable_ptr(const_cast<uint8_t*>(byte_enable));
  gp.set_byte_enable_length(byte_enable ? size : 0);
  gp.set_dmi_allowed(false);
  gp.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
  // The request leaves at the issuing core's cycle (never before now); times in ticks.
  const uint64_t now = m_clock.now();
  const uint64_t at = m_kernel_start.value() + m_clock.cycle_ticks() * cycle;
  sc_core::sc_time delay = at <= now          ? sc_core::SC_ZERO_TIME
                           : m_kernel_aligned ? m_clock.until(m_kernel_start_cycle + cycle)
                                              : sc_core::sc_time::from_value(at - now);
  vp::InitiatorTag::Scope who(gp, m_source_tag);
  bus->b_transport(gp, delay);
  if (gp.is_response_error()) {
    error.bus_error = gp.get_response_status() != tlm::TLM_ADDRESS_ERROR_RESPONSE;
    error.text = fmt::format("{:#010x}: {}", addr, gp.get_response_string());
    return cpu::MemStatus::FAULT;
  }
  const uint64_t end = now + delay.value() - m_kernel_start.value();
  done = std::max(cycle, m_clock.cycles_ceil(end));
  return cpu::MemStatus::OK;
}

void SimtDevice::account(uint32_t addr, uint32_t bytes, bool is_read) {
  if (m_dmi_account && addr >= m_dmi_account_base &&
      addr - m_dmi_account_base < m_dmi_account->params().size)
    m_dmi_account->account(addr - m_dmi_account_base, bytes, is_read, m_source_tag);
}

void SimtDevice::end_of_elaboration() {
  if (trav_out.size()) {
    m_grug =
        std::make_unique<GrugAccel>(m_params.cluster.thread_slots(), *trav_out[0], m_params.cycle);
    m_cluster->set_accelerator(m_grug.get());
  }
}

void SimtDevice::invalidate_direct_mem_ptr(sc_dt::uint64, sc_dt::uint64) {
  m_cluster->invalidate_memory();
}

} // namespace simt
