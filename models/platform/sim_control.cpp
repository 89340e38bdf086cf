#include "models/platform/sim_control.h"

#include "models/platform/generated/sim_control_regs.h"
#include "tlm/log.h"

#include <utility>

namespace platform {

namespace rdl = sim_control_regs;

SimControlParams SimControlParams::from_config(vp::Config& config, const sc_core::sc_time& cycle) {
  SimControlParams p;
  p.cycle = cycle;
  p.stop_on_exit =
      config.get<bool>("sim_control.stop_on_exit", p.stop_on_exit,
                       "stop the simulation (sc_stop) when firmware or the core requests an exit; "
                       "false: only notify the platform");
  p.register_latency = vp::Device::register_latency_key(config, "sim_control.register_latency",
                                                        p.register_latency, "sim-control");
  return p;
}

SimControl::SimControl(const sc_core::sc_module_name& name, const SimControlParams& params,
                       vp::StatGroup* stats_parent)
    : vp::Device(name, rdl::BLOCK, params.cycle, params.register_latency, stats_parent),
      m_params(params) {
  m_stat_exit_requests = &stats().counter(
      "exit_requests", "count", "exit requests (EXIT writes, tohost, faults); the first one wins");
  stats().formula("exit_code", "code", "exit code of the run (0 while none was requested)",
                  [this] { return static_cast<double>(m_exit_code); });

  // The exit takes effect at the writer's simulated time, not at the start of its quantum.
  regs.reg(rdl::EXIT_INDEX).sync_on_write().on_write(this, &SimControl::write_exit);
}

void SimControl::write_exit(uint32_t, uint32_t new_value) {
  request_exit(new_value, "EXIT register written");
  // Once the run exits, EXIT keeps the code it exits with.
  regs.reg(rdl::EXIT_INDEX).set(m_exit_code);
}

void SimControl::request_exit(uint32_t code, const std::string& reason) {
  ++*m_stat_exit_requests;
  if (m_exit_requested) {
    vp::log_info(name(), "exit request with code {} ({}) ignored: the run already exits with {}",
                 code, reason, m_exit_code);
    return;
  }
  m_exit_requested = true;
  m_exit_code = code;
  m_exit_reason = reason;
  m_exit_time = sc_core::sc_time_stamp();
  // EXIT reads return the last code, whoever requested the exit.
  regs.reg(rdl::EXIT_INDEX).set(code);
  vp::log_info(name(), "exit with code {} (process status {}) at {}: {}", code, process_status(),
               m_exit_time.to_string(), reason);
  if (sc_core::sc_is_running())
    m_exit_event.notify(sc_core::SC_ZERO_TIME);
  for (const ExitListener& listener : m_listeners)
    listener(code, reason);
  if (m_params.stop_on_exit)
    stop_simulation();
}

void SimControl::on_exit(ExitListener listener) {
  m_listeners.push_back(std::move(listener));
}

uint32_t SimControl::scratch(uint32_t index) {
  return regs.array(rdl::SCRATCH_INDEX)[index].get();
}

void SimControl::stop_simulation() {
  if (sc_core::sc_get_curr_simcontext()->sim_status() != sc_core::SC_SIM_USER_STOP)
    sc_core::sc_stop();
}

void SimControl::reset() {
  regs.reset();
  m_exit_requested = false;
  m_exit_code = 0;
  m_exit_reason.clear();
  m_exit_time = sc_core::SC_ZERO_TIME;
}

} // namespace platform
