#pragma once
/// Interrupt controller of the host core (models/platform/irq_controller.rdl,
/// docs/registers/irq_controller.md). Source n (bit n; PLATFORM_IRQ_SIMT, PLATFORM_IRQ_GRUG)
/// is driven through the port `irq_in[n]` (bind a device's sc_out<bool> through an
/// sc_signal<bool>) or set_source(); a rising edge latches PENDING[n], and ACK clears it only
/// once the line is low again. The output level is (PENDING & ENABLE) != 0; it reaches the
/// core through on_level_change() at once (use this for mip.MEIP: an ACK then takes effect
/// before the core's next instruction) and through the optional port `irq`, written one
/// delta later by this module's own process (so the signal has a single writer).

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

struct IrqControllerParams {
  uint32_t register_latency = 1; ///< cycles per register access
  sc_core::sc_time cycle = sc_core::sc_time(1, sc_core::SC_NS);

  /// Declares and reads the irq_controller.* keys; `cycle` is the platform clock.
  static IrqControllerParams from_config(vp::Config& config, const sc_core::sc_time& cycle);
};

class IrqController : public vp::Device {
public:
  using LevelListener = std::function<void(bool level)>;
  using SourcePort =
      sc_core::sc_port<sc_core::sc_signal_in_if<bool>, 1, sc_core::SC_ZERO_OR_MORE_BOUND>;
  using OutputPort =
      sc_core::sc_port<sc_core::sc_signal_inout_if<bool>, 1, sc_core::SC_ZERO_OR_MORE_BOUND>;

private:
  struct SourceStats {
    vp::Counter* requests; ///< rising edges (requests latched)
    vp::Counter* acks;     ///< ACKs of a pending request
  };

  uint32_t m_num_sources;
  uint32_t m_source_mask;
  std::vector<std::string> m_source_names; ///< field names of RAW, by bit
  uint32_t m_lines = 0;                    ///< current source levels
  bool m_level = false;                    ///< output level
  sc_core::sc_event m_drive_event;
  std::vector<LevelListener> m_listeners;

  std::vector<SourceStats> m_source_stats;
  vp::Counter* m_stat_assertions;

  void write_enable(uint32_t old_value, uint32_t new_value);
  void write_ack(uint32_t old_value, uint32_t new_value);
  /// Recomputes the output level; tells the listeners and the drive process on a change.
  void update_level();
  void drive_output();
  uint32_t check_source(uint32_t source) const;
  void end_of_elaboration() override;
  void start_of_simulation() override;

public:
  sc_core::sc_vector<SourcePort> irq_in; ///< one optional line per source, by bit number
  OutputPort irq;                        ///< optional: the core's external interrupt line

  /// Throws std::invalid_argument naming the controller if the generated register table's
  /// RAW, PENDING, ENABLE and ACK fields disagree. Stats go under `stats_parent` as a child
  /// named like the module, else into an own root group.
  IrqController(const sc_core::sc_module_name& name, const IrqControllerParams& params,
                vp::StatGroup* stats_parent = nullptr);

  /// Sets source `source`'s line (as a bound irq_in port does on a value change). Throws
  /// std::invalid_argument naming the controller and the source if there is no such source.
  void set_source(uint32_t source, bool level);
  void raise(uint32_t source) { set_source(source, true); }
  void lower(uint32_t source) { set_source(source, false); }
  /// Adds a listener called at once with the new level whenever the output level changes.
  void on_level_change(LevelListener listener);

  bool level() const { return m_level; }
  uint32_t num_sources() const { return m_num_sources; }
  /// The source's name as the register table spells it ("SIMT", "GRUG").
  const std::string& source_name(uint32_t source) const;
  uint32_t raw() const;
  uint32_t pending() const;
  uint32_t enabled() const;

  /// Power-on state: registers to reset values, then every high line latched as pending (as
  /// after an ACK); the output follows. Listeners and stats are kept.
  void reset();
};

} // namespace platform
