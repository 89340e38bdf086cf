#pragma once
/// Whole-cycle views of SystemC time for hot paths (a bus or memory model, per transaction):
/// the current time in ticks and in cycles without a library call or a division per call,
/// and delays of whole cycles copied from a table made once (sc_time::from_value() is a
/// library call). Every result equals the plain sc_time / division arithmetic exactly.

#include "tlm/divider.h"

#include <systemc>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vp {

class CycleClock {
public:
  /// A cycle of one tick and no table (assign a real clock once the cycle is known valid).
  CycleClock() : m_simc(sc_core::sc_get_curr_simcontext()) {}
  /// `cycle` must be at least one tick of the time resolution; delays of fewer than
  /// `table_cycles` cycles come from the table.
  explicit CycleClock(const sc_core::sc_time& cycle, size_t table_cycles = 4096)
      : m_simc(sc_core::sc_get_curr_simcontext()), m_per_cycle(cycle.value()) {
    m_table.reserve(table_cycles);
    for (uint64_t c = 0; c < table_cycles; ++c)
      m_table.push_back(sc_core::sc_time::from_value(c * cycle.value()));
  }

  uint64_t cycle_ticks() const { return m_per_cycle.divisor(); }
  /// Ticks in whole cycles, rounded down and up (with the wrap-around of (t + c - 1) / c).
  uint64_t cycles(uint64_t ticks) const { return m_per_cycle.quotient(ticks); }
  uint64_t cycles_ceil(uint64_t ticks) const { return m_per_cycle.ceil_quotient(ticks); }

  /// The current simulation time in ticks (sc_time_stamp()); refreshes now_cycle().
  uint64_t now() {
    const uint64_t t = m_simc->time_stamp().value();
    if (t != m_now) {
      m_now = t;
      m_now_cycle = m_per_cycle.quotient(t);
      m_now_aligned = m_now_cycle * cycle_ticks() == t;
    }
    return t;
  }
  /// now() in whole cycles, rounded down, as of the last now().
  uint64_t now_cycle() const { return m_now_cycle; }

  /// The delay from the time of the last now() to the start of cycle `at`, which must not
  /// lie before it: sc_time::from_value(at * cycle_ticks() - now()).
  sc_core::sc_time until(uint64_t at) const {
    if (m_now_aligned && at - m_now_cycle < m_table.size())
      return m_table[at - m_now_cycle];
    return sc_core::sc_time::from_value(at * cycle_ticks() - m_now);
  }

private:
  sc_core::sc_simcontext* m_simc;
  Divider m_per_cycle; // by the cycle in ticks
  uint64_t m_now = 0;
  uint64_t m_now_cycle = 0;
  bool m_now_aligned = true;             // m_now is a whole number of cycles
  std::vector<sc_core::sc_time> m_table; // [c]: c cycles
};

} // namespace vp
