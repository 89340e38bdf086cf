#pragma once
/// Simulation control (models/platform/sim_control.rdl, docs/registers/sim_control.md): the one
/// place that ends a run. A write of EXIT, the host core's HTIF `tohost` path and fault reports
/// all call request_exit(); the first request wins. It records code, reason and time, notifies
/// exit_event() and the on_exit() listeners (e.g. the host core, so it stops issuing), then,
/// unless `sim_control.stop_on_exit` is false, calls sc_stop() (stop_simulation()). EXIT then
/// reads the code the run exits with; EXIT writes after the first request change nothing.

#include "tlm/config.h"
#include "tlm/device.h"
#include "tlm/register_bank.h"
#include "tlm/stats.h"

#include <systemc>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace platform {

struct SimControlParams {
  bool stop_on_exit = true;      ///< sc_stop() on an exit request; else only the event
  uint32_t register_latency = 1; ///< cycles per register access
  sc_core::sc_time cycle = sc_core::sc_time(1, sc_core::SC_NS);

  /// Declares and reads the sim_control.* keys; `cycle` is the platform clock.
  static SimControlParams from_config(vp::Config& config, const sc_core::sc_time& cycle);
};

class SimControl : public vp::Device {
public:
  /// Called once, at the exit request, with the code and the reason.
  using ExitListener = std::function<void(uint32_t code, const std::string& reason)>;

private:
  SimControlParams m_params;
  bool m_exit_requested = false;
  uint32_t m_exit_code = 0;
  std::string m_exit_reason;
  sc_core::sc_time m_exit_time;
  sc_core::sc_event m_exit_event;
  std::vector<ExitListener> m_listeners;

  vp::Counter* m_stat_exit_requests;

  void write_exit(uint32_t old_value, uint32_t new_value);

public:
  /// Stats go under `stats_parent` as a child named like the module, else into an own root.
  SimControl(const sc_core::sc_module_name& name, const SimControlParams& params,
             vp::StatGroup* stats_parent = nullptr);

  /// Ends the run with `code` (the process status is `code & 0xff`) at the current simulated
  /// time; `reason` names the cause for the log ("EXIT register", "HTIF tohost", a fault).
  /// Later requests are logged and ignored. Call it from any process, or from sc_main between
  /// sc_start() calls.
  void request_exit(uint32_t code, const std::string& reason);
  /// Adds a listener called once, at the first exit request, before any sc_stop().
  void on_exit(ExitListener listener);

  bool exit_requested() const { return m_exit_requested; }
  uint32_t exit_code() const { return m_exit_code; }
  /// The simulator's process status for the exit code: `exit_code() & 0xff`.
  int process_status() const { return static_cast<int>(m_exit_code & 0xffu); }
  const std::string& exit_reason() const { return m_exit_reason; }
  const sc_core::sc_time& exit_time() const { return m_exit_time; }
  /// Notified (delta) at the exit request, also when stop_on_exit is false.
  const sc_core::sc_event& exit_event() const { return m_exit_event; }
  /// SCRATCH[index] as last written (hardware view, no side effects).
  uint32_t scratch(uint32_t index);
  const SimControlParams& params() const { return m_params; }

  /// sc_stop() unless the simulation is already stopping: never warns about a second stop.
  static void stop_simulation();

  /// Power-on state: registers to reset values, no exit requested; listeners and stats kept.
  void reset();
};

} // namespace platform
