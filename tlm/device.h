#pragma once
/// The preamble every register-mapped device shares, in one place (as VCML's peripheral): the
/// module, its register bank `regs` on the target socket `in` with a latency of
/// register_latency cycles per access, and its statistics group: a child named like the
/// module under the caller's group, or an own root without one.

#include "tlm/config.h"
#include "tlm/register_bank.h"
#include "tlm/stats.h"

#include <systemc>

#include <cstdint>
#include <memory>
#include <string>

namespace vp {

class Device : public sc_core::sc_module {
public:
  RegisterBank regs; ///< the register block (bind the bus to `in`)
  tlm_utils::simple_target_socket<RegisterBank>& in;

  StatGroup& stats() { return *m_stats; }

  /// Declares and reads `key` (e.g. "uart.register_latency"): cycles per register access of
  /// `block` (for its description), 0 to 1000; vp::ConfigError naming the key outside them.
  static uint32_t register_latency_key(Config& config, const std::string& key,
                                       uint32_t default_cycles, const std::string& block);

protected:
  /// `register_latency` cycles of `cycle` per register access; statistics under
  /// `stats_parent` (nullptr: an own root group).
  Device(const sc_core::sc_module_name& name, const RegisterBlockSpec& block,
         const sc_core::sc_time& cycle, uint32_t register_latency, StatGroup* stats_parent);

private:
  std::unique_ptr<StatGroup> m_own_stats;
  StatGroup* m_stats;
};

} // namespace vp
