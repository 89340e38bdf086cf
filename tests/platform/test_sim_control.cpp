/// SimControl on a real socket in simulated time: reset values, access rules, the exit request
/// from the EXIT register and from request_exit(), and the bank's error responses.

#include "firmware/include/generated/sim_control_regs.h"
#include "models/platform/generated/sim_control_regs.h"
#include "models/platform/sim_control.h"
#include "tests/tlm/register_test_harness.h"
#include "tlm/log.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace {

namespace rdl = platform::sim_control_regs;
using sc_core::SC_NS;
using sc_core::sc_time;

constexpr uint32_t ID_VALUE = 0x53494d43u; // 'SIMC'

platform::SimControlParams params(bool stop_on_exit) {
  platform::SimControlParams p;
  p.stop_on_exit = stop_on_exit;
  return p;
}

uint64_t warnings() {
  return vp::Log::get().count(vp::LogLevel::WARNING);
}

TEST(SimControl, ResetValuesAndAccessRules) {
  platform::SimControl sim("sim", params(true));
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(sim.in);
  bool done = false;
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    EXPECT_EQ(read_ok(c, rdl::ID_OFFSET), ID_VALUE);
    EXPECT_EQ(read_ok(c, rdl::EXIT_OFFSET), 0u);
    for (uint32_t i = 0; i < rdl::SCRATCH_COUNT; ++i)
      EXPECT_EQ(read_ok(c, rdl::SCRATCH_OFFSET + i * rdl::SCRATCH_STRIDE), 0u) << i;

    // ID is read-only: the write is refused and changes nothing.
    const uint64_t before = warnings();
    EXPECT_EQ(c.write(rdl::ID_OFFSET, 0x12345678u), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(warnings(), before + 1);
    EXPECT_EQ(read_ok(c, rdl::ID_OFFSET), ID_VALUE);

    // SCRATCH registers are independent read-write words without side effects.
    for (uint32_t i = 0; i < rdl::SCRATCH_COUNT; ++i)
      write_ok(c, rdl::SCRATCH_OFFSET + i * rdl::SCRATCH_STRIDE, 0xa5a50000u + i);
    for (uint32_t i = 0; i < rdl::SCRATCH_COUNT; ++i) {
      EXPECT_EQ(read_ok(c, rdl::SCRATCH_OFFSET + i * rdl::SCRATCH_STRIDE), 0xa5a50000u + i);
      EXPECT_EQ(sim.scratch(i), 0xa5a50000u + i);
    }
    EXPECT_FALSE(sim.exit_requested());
    done = true;
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  EXPECT_TRUE(done);
  // The firmware header and the model's table agree on the layout.
  EXPECT_EQ(SIM_CONTROL_REGS__ID__ID_reset, ID_VALUE);
}

TEST(SimControl, ExitWriteStopsTheSimulationAtTheWriteTime) {
  platform::SimControl sim("sim", params(true));
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(sim.in);
  std::vector<std::pair<uint32_t, std::string>> heard;
  sim.on_exit([&](uint32_t code, const std::string& reason) { heard.emplace_back(code, reason); });
  bool ran_past_exit = false;
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    sc_core::wait(sc_time(100, SC_NS));
    // A loosely timed initiator 40 ns ahead of the kernel: the write syncs, so the exit happens
    // at 100 + 40 + 1 (access latency) ns, not at the start of the quantum.
    c.issue_delay = sc_time(40, SC_NS);
    write_ok(c, rdl::EXIT_OFFSET, 3);
    c.issue_delay = sc_core::SC_ZERO_TIME;
    sc_core::wait(sc_time(1, SC_NS));
    ran_past_exit = true; // sc_stop() ended the run before this
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_MS));
  EXPECT_TRUE(sim.exit_requested());
  EXPECT_EQ(sim.exit_code(), 3u);
  EXPECT_EQ(sim.process_status(), 3);
  EXPECT_EQ(sim.exit_time(), sc_time(141, SC_NS));
  EXPECT_EQ(sc_core::sc_time_stamp(), sc_time(141, SC_NS));
  EXPECT_EQ(sc_core::sc_get_status(), sc_core::SC_STOPPED);
  EXPECT_FALSE(ran_past_exit);
  ASSERT_EQ(heard.size(), 1u);
  EXPECT_EQ(heard[0].first, 3u);
  EXPECT_EQ(heard[0].second, sim.exit_reason());
  EXPECT_EQ(sim.regs.reg("EXIT").get(), 3u);
}

TEST(SimControl, WithoutStopOnExitTheEventFiresAndTheRunGoesOn) {
  platform::SimControl sim("sim", params(false));
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(sim.in);
  sc_time seen_at = sc_core::SC_ZERO_TIME;
  sc_core::sc_spawn([&] {
    sc_core::wait(sim.exit_event());
    seen_at = sc_core::sc_time_stamp();
  });
  bool continued = false;
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    sc_core::wait(sc_time(10, SC_NS));
    write_ok(c, rdl::EXIT_OFFSET, 0x1ff);
    // EXIT reads back the code; the process status keeps its low byte.
    EXPECT_EQ(read_ok(c, rdl::EXIT_OFFSET), 0x1ffu);
    sc_core::wait(sc_time(100, SC_NS));
    continued = true;
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  EXPECT_TRUE(continued);
  EXPECT_EQ(sc_core::sc_time_stamp(), sc_time(1, sc_core::SC_US));
  EXPECT_EQ(seen_at, sc_time(11, SC_NS));
  EXPECT_EQ(sim.exit_time(), sc_time(11, SC_NS));
  EXPECT_EQ(sim.exit_code(), 0x1ffu);
  EXPECT_EQ(sim.process_status(), 0xff);
}

TEST(SimControl, FirstExitRequestWins) {
  platform::SimControl sim("sim", params(false));
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(sim.in);
  int calls = 0;
  sim.on_exit([&](uint32_t code, const std::string& reason) {
    ++calls;
    EXPECT_EQ(code, 7u);
    EXPECT_EQ(reason, "HTIF tohost");
  });
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    sc_core::wait(sc_time(5, SC_NS));
    sim.request_exit(7, "HTIF tohost"); // as the host core's tohost path does
    write_ok(c, rdl::EXIT_OFFSET, 9);   // a later EXIT write does not change the outcome
    EXPECT_EQ(read_ok(c, rdl::EXIT_OFFSET), 7u);
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(sim.exit_code(), 7u);
  EXPECT_EQ(sim.exit_reason(), "HTIF tohost");
  EXPECT_EQ(sim.exit_time(), sc_time(5, SC_NS));
  const auto stats = sim.stats().to_json();
  EXPECT_EQ(stats.at("sim.exit_requests").at("value"), 2);
  EXPECT_EQ(stats.at("sim.exit_code").at("value"), 7.0);

  sim.reset();
  EXPECT_FALSE(sim.exit_requested());
  EXPECT_EQ(sim.regs.reg("EXIT").get(), 0u);
}

TEST(SimControl, RequestExitFromScMainStopsThePausedSimulation) {
  platform::SimControl sim("sim", params(true));
  vp_test::RegisterInitiator idle("idle");
  idle.out.bind(sim.in);
  sc_core::sc_start(sc_time(20, SC_NS));
  sim.request_exit(1, "fault: illegal instruction");
  EXPECT_TRUE(sim.exit_requested());
  EXPECT_EQ(sim.exit_time(), sc_time(20, SC_NS));
  EXPECT_EQ(sc_core::sc_get_curr_simcontext()->sim_status(), sc_core::SC_SIM_USER_STOP);
  platform::SimControl::stop_simulation(); // a second stop is silent
  EXPECT_EQ(sim.process_status(), 1);
}

TEST(SimControl, BadAccessesAreAnsweredByTheBank) {
  platform::SimControl sim("sim", params(true));
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(sim.in);
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    uint32_t v = 0;
    for (uint64_t addr : {uint64_t{0x8}, uint64_t{0xc}, uint64_t{0x20}, uint64_t{0xffc}}) {
      const uint64_t before = warnings();
      EXPECT_EQ(c.read(addr, v), tlm::TLM_ADDRESS_ERROR_RESPONSE) << addr;
      EXPECT_EQ(c.write(addr, 1), tlm::TLM_ADDRESS_ERROR_RESPONSE) << addr;
      EXPECT_EQ(warnings(), before + 2);
    }
    // A byte write to EXIT is a burst error and does not end the run.
    unsigned char byte = 1;
    EXPECT_EQ(c.access(tlm::TLM_WRITE_COMMAND, rdl::EXIT_OFFSET, &byte, 1),
              tlm::TLM_BURST_ERROR_RESPONSE);
    unsigned char word[4] = {1, 0, 0, 0};
    EXPECT_EQ(c.access(tlm::TLM_WRITE_COMMAND, rdl::EXIT_OFFSET + 2, word, 4),
              tlm::TLM_BURST_ERROR_RESPONSE);
    EXPECT_EQ(c.access(tlm::TLM_WRITE_COMMAND, rdl::EXIT_OFFSET, word, 4, {0xff, 0, 0, 0}),
              tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    EXPECT_FALSE(sim.exit_requested());
    EXPECT_EQ(read_ok(c, rdl::EXIT_OFFSET), 0u);
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  EXPECT_FALSE(sim.exit_requested());
  EXPECT_EQ(sc_core::sc_time_stamp(), sc_time(1, sc_core::SC_US));
}

TEST(SimControl, ConfigKeysSetStopAndLatency) {
  vp::Config config;
  config.set_from_string("sim_control.stop_on_exit=false");
  config.set_from_string("sim_control.register_latency=5");
  const auto p = platform::SimControlParams::from_config(config, sc_time(2, SC_NS));
  EXPECT_FALSE(p.stop_on_exit);
  EXPECT_EQ(p.register_latency, 5u);
  EXPECT_NO_THROW(config.check_unused());
  platform::SimControl sim("sim", p);
  EXPECT_EQ(sim.regs.access_latency(), sc_time(10, SC_NS));
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(sim.in);
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    EXPECT_EQ(read_ok(c, rdl::SCRATCH_OFFSET), 0u);
    EXPECT_EQ(c.last_delay, sc_time(10, SC_NS));
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
}

// Apart from the simulation above: AddressSanitizer misreads a throw on the main stack once
// SystemC has switched coroutine stacks (a false stack-use-after-scope in sigaltstack).
TEST(SimControl, BadConfigValueNamesTheKey) {
  vp::Config bad;
  bad.set_from_string("sim_control.register_latency=-1");
  try {
    platform::SimControlParams::from_config(bad, sc_time(1, SC_NS));
    FAIL() << "expected vp::ConfigError";
  } catch (const vp::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sim_control.register_latency"), std::string::npos)
        << e.what();
  }
}

} // namespace
