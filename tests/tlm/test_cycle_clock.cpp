// vp::CycleClock against plain sc_time arithmetic: the current cycle, and delays from the
// table and beyond it, at simulation times on and between cycle edges.

#include "tlm/cycle_clock.h"

#include <gtest/gtest.h>

#include <systemc>

#include <cstdint>
#include <vector>

namespace {

using sc_core::sc_time;

/// Advances simulated time by `steps` and checks the clock at every stop.
struct ClockProbe : sc_core::sc_module {
  vp::CycleClock clock;
  sc_time cycle;
  std::vector<sc_time> steps;
  unsigned checked = 0;

  SC_HAS_PROCESS(ClockProbe);
  ClockProbe(const sc_core::sc_module_name& name, const sc_time& c, size_t table)
      : sc_core::sc_module(name), clock(c, table), cycle(c) {
    SC_THREAD(run);
  }

  void run() {
    const uint64_t ticks = cycle.value();
    for (const sc_time& step : steps) {
      sc_core::wait(step);
      const uint64_t now = sc_core::sc_time_stamp().value();
      ASSERT_EQ(clock.now(), now);
      ASSERT_EQ(clock.now_cycle(), now / ticks);
      for (uint64_t ahead = 0; ahead < 40; ++ahead) {
        // Cycles from the next edge on (never before now), in and beyond the table.
        const uint64_t at = (now + ticks - 1) / ticks + ahead * ahead;
        ASSERT_EQ(clock.until(at), sc_time::from_value(at * ticks - now))
            << "at cycle " << at << ", now " << now;
        ++checked;
      }
      ASSERT_EQ(clock.cycles_ceil(now + 1), (now + 1 + ticks - 1) / ticks);
    }
  }
};

TEST(CycleClock, DelaysEqualPlainTimeArithmetic) {
  const sc_time cycle(1, sc_core::SC_NS);
  ClockProbe probe("probe", cycle, 64); // a small table: many delays lie beyond it
  const sc_time ps(1, sc_core::SC_PS);
  probe.steps = {sc_core::SC_ZERO_TIME,
                 cycle * 3.0,
                 ps * 250.0,
                 ps * 750.0,
                 cycle * 100.0,
                 ps * 1.0,
                 ps * 999.0,
                 cycle * 7.0,
                 ps * 1001.0};
  sc_core::sc_start();
  EXPECT_EQ(probe.checked, probe.steps.size() * 40);
}

} // namespace
