/// IrqController on a real socket in simulated time: reset values, access rules, edge latching,
/// ENABLE masking, ACK with the line still high, the output level through the listener and the
/// port, sources driven by signals, synchronised reads, and the bank's error responses.

#include "firmware/include/generated/irq_controller_regs.h"
#include "firmware/include/platform_map.h"
#include "models/platform/generated/irq_controller_regs.h"
#include "models/platform/irq_controller.h"
#include "tests/tlm/register_test_harness.h"
#include "tlm/log.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace {

namespace rdl = platform::irq_controller_regs;
using sc_core::SC_NS;
using sc_core::sc_time;

constexpr uint32_t SIMT = PLATFORM_IRQ_SIMT;
constexpr uint32_t GRUG = PLATFORM_IRQ_GRUG;
constexpr uint32_t SIMT_BIT = 1u << SIMT;
constexpr uint32_t GRUG_BIT = 1u << GRUG;

uint64_t warnings() {
  return vp::Log::get().count(vp::LogLevel::WARNING);
}

uint64_t stat(platform::IrqController& irqc, const std::string& key) {
  return irqc.stats().to_json().at(key).at("value").get<uint64_t>();
}

/// Records each output level change with its time.
struct LevelLog {
  std::vector<std::pair<bool, sc_time>> changes;
  void attach(platform::IrqController& irqc) {
    irqc.on_level_change(
        [this](bool level) { changes.emplace_back(level, sc_core::sc_time_stamp()); });
  }
};

TEST(IrqController, ResetValuesAndAccessRules) {
  platform::IrqController irqc("irqc", {});
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(irqc.in);
  EXPECT_EQ(irqc.num_sources(), 2u);
  EXPECT_EQ(irqc.source_name(SIMT), "SIMT");
  EXPECT_EQ(irqc.source_name(GRUG), "GRUG");
  // The firmware header and the model's table agree on the source bits.
  EXPECT_EQ(IRQ_CONTROLLER_REGS__PENDING__SIMT_bm, rdl::PENDING_SIMT_MASK);
  EXPECT_EQ(IRQ_CONTROLLER_REGS__PENDING__GRUG_bm, rdl::PENDING_GRUG_MASK);
  EXPECT_EQ(rdl::PENDING_SIMT_MASK, SIMT_BIT);
  EXPECT_EQ(rdl::PENDING_GRUG_MASK, GRUG_BIT);
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    for (uint32_t off : {rdl::RAW_OFFSET, rdl::PENDING_OFFSET, rdl::ENABLE_OFFSET, rdl::ACK_OFFSET})
      EXPECT_EQ(read_ok(c, off), 0u) << off;
    // RAW and PENDING are read-only.
    const uint64_t before = warnings();
    EXPECT_EQ(c.write(rdl::RAW_OFFSET, 3), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(c.write(rdl::PENDING_OFFSET, 3), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(warnings(), before + 2);
    EXPECT_EQ(read_ok(c, rdl::RAW_OFFSET), 0u);
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), 0u);
    // ENABLE keeps only the source bits; ACK is write-only and reads 0.
    write_ok(c, rdl::ENABLE_OFFSET, 0xffffffffu);
    EXPECT_EQ(read_ok(c, rdl::ENABLE_OFFSET), SIMT_BIT | GRUG_BIT);
    write_ok(c, rdl::ACK_OFFSET, 0xffffffffu);
    EXPECT_EQ(read_ok(c, rdl::ACK_OFFSET), 0u);
    EXPECT_FALSE(irqc.level()); // enabled but nothing pending
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  EXPECT_EQ(stat(irqc, "irqc.simt.acks"), 0u); // an ACK of nothing pending counts nothing
}

TEST(IrqController, RaiseEnablePendingAckSequence) {
  platform::IrqController irqc("irqc", {});
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(irqc.in);
  sc_core::sc_signal<bool> meip("meip");
  irqc.irq.bind(meip);
  LevelLog log;
  log.attach(irqc);
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    sc_core::wait(sc_time(10, SC_NS));
    irqc.raise(SIMT); // the SIMT cluster signals "kernel done" while masked
    EXPECT_EQ(read_ok(c, rdl::RAW_OFFSET), SIMT_BIT);
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), SIMT_BIT);
    EXPECT_FALSE(irqc.level());
    EXPECT_TRUE(log.changes.empty());

    write_ok(c, rdl::ENABLE_OFFSET, SIMT_BIT); // at 13 ns (1 ns per access)
    EXPECT_TRUE(irqc.level());
    EXPECT_TRUE(meip.read());

    // ACK while the line is still high: the request stays pending, the level high.
    write_ok(c, rdl::ACK_OFFSET, SIMT_BIT);
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), SIMT_BIT);
    EXPECT_TRUE(irqc.level());

    // The driver clears the cause in the device, then acknowledges.
    irqc.lower(SIMT);
    EXPECT_EQ(read_ok(c, rdl::RAW_OFFSET), 0u);
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), SIMT_BIT); // latched
    write_ok(c, rdl::ACK_OFFSET, SIMT_BIT);               // at 18 ns
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), 0u);
    EXPECT_FALSE(irqc.level());
    sc_core::wait(sc_core::SC_ZERO_TIME);
    EXPECT_FALSE(meip.read());

    // A new rising edge latches again.
    sc_core::wait(sc_time(100, SC_NS));
    irqc.raise(SIMT);
    EXPECT_TRUE(irqc.level()); // the listener sees it at once...
    EXPECT_FALSE(meip.read()); // ... the port one delta later
    sc_core::wait(sc_core::SC_ZERO_TIME);
    EXPECT_TRUE(meip.read());
    irqc.lower(SIMT);
    EXPECT_TRUE(irqc.level()); // a pulse stays latched until acknowledged
    write_ok(c, rdl::ACK_OFFSET, SIMT_BIT);
    EXPECT_FALSE(irqc.level());
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  ASSERT_EQ(log.changes.size(), 4u);
  EXPECT_EQ(log.changes[0], std::make_pair(true, sc_time(13, SC_NS)));
  EXPECT_EQ(log.changes[1], std::make_pair(false, sc_time(18, SC_NS)));
  EXPECT_EQ(log.changes[2], std::make_pair(true, sc_time(119, SC_NS)));
  EXPECT_EQ(log.changes[3], std::make_pair(false, sc_time(120, SC_NS)));
  EXPECT_EQ(stat(irqc, "irqc.simt.requests"), 2u);
  EXPECT_EQ(stat(irqc, "irqc.simt.acks"), 3u);
  EXPECT_EQ(stat(irqc, "irqc.grug.requests"), 0u);
  EXPECT_EQ(stat(irqc, "irqc.assertions"), 2u);
}

TEST(IrqController, MaskedSourceStaysPendingWithoutInterrupting) {
  platform::IrqController irqc("irqc", {});
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(irqc.in);
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    write_ok(c, rdl::ENABLE_OFFSET, SIMT_BIT);
    irqc.raise(GRUG);
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), GRUG_BIT);
    EXPECT_FALSE(irqc.level()); // GRUG is masked
    irqc.raise(SIMT);
    EXPECT_TRUE(irqc.level());
    irqc.lower(SIMT);
    write_ok(c, rdl::ACK_OFFSET, SIMT_BIT);
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), GRUG_BIT);
    EXPECT_FALSE(irqc.level()); // only the masked request is left
    write_ok(c, rdl::ENABLE_OFFSET, SIMT_BIT | GRUG_BIT);
    EXPECT_TRUE(irqc.level()); // unmasking a pending request interrupts
    write_ok(c, rdl::ENABLE_OFFSET, 0);
    EXPECT_FALSE(irqc.level());
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), GRUG_BIT); // masking does not drop it
    // Acknowledging one source leaves the other alone.
    write_ok(c, rdl::ENABLE_OFFSET, GRUG_BIT);
    irqc.lower(GRUG);
    write_ok(c, rdl::ACK_OFFSET, SIMT_BIT);
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), GRUG_BIT);
    EXPECT_TRUE(irqc.level());
    write_ok(c, rdl::ACK_OFFSET, GRUG_BIT);
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), 0u);
    EXPECT_FALSE(irqc.level());
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  EXPECT_EQ(stat(irqc, "irqc.grug.requests"), 1u);
  EXPECT_EQ(stat(irqc, "irqc.grug.acks"), 1u);
  EXPECT_EQ(stat(irqc, "irqc.assertions"), 3u);
}

/// A device whose interrupt line is an sc_out<bool> (as the GrUG unit's `irq`).
struct PulseDevice : sc_core::sc_module {
  sc_core::sc_out<bool> irq{"irq"};
  std::vector<std::pair<sc_time, bool>> script; ///< absolute times
  SC_HAS_PROCESS(PulseDevice);
  explicit PulseDevice(const sc_core::sc_module_name& name) : sc_core::sc_module(name) {
    SC_THREAD(run);
  }
  void run() {
    for (const auto& [t, level] : script) {
      sc_core::wait(t - sc_core::sc_time_stamp());
      irq.write(level);
    }
  }
};

TEST(IrqController, SignalDrivenSourcesAndSynchronisedReads) {
  platform::IrqController irqc("irqc", {});
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(irqc.in);
  PulseDevice simt("simt");
  sc_core::sc_signal<bool> simt_line("simt_line");
  simt.irq.bind(simt_line);
  irqc.irq_in[SIMT].bind(simt_line);
  // GRUG's line is high from the start: it is pending at time 0 without an edge. A device
  // that drives its line from several processes needs a many-writers signal; it binds alike.
  sc_core::sc_signal<bool, sc_core::SC_MANY_WRITERS> grug_line("grug_line", true);
  irqc.irq_in[GRUG].bind(grug_line);
  sc_core::sc_signal<bool> meip("meip");
  irqc.irq.bind(meip);
  std::vector<std::pair<bool, sc_time>> core_view;
  sc_core::sc_spawn([&] {
    for (;;) {
      sc_core::wait(meip.value_changed_event());
      core_view.emplace_back(meip.read(), sc_core::sc_time_stamp());
    }
  });

  // A 5 ns pulse at 50 ns, and a level that goes high at 300 ns.
  simt.script = {
      {sc_time(50, SC_NS), true}, {sc_time(55, SC_NS), false}, {sc_time(300, SC_NS), true}};
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    // A loosely timed reader 40 ns ahead reads at 41 ns: before the pulse.
    c.issue_delay = sc_time(40, SC_NS);
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), GRUG_BIT);
    EXPECT_EQ(sc_core::sc_time_stamp(), sc_time(41, SC_NS));
    EXPECT_EQ(read_ok(c, rdl::RAW_OFFSET), GRUG_BIT); // at 82 ns: the pulse is over...
    EXPECT_EQ(sc_core::sc_time_stamp(), sc_time(82, SC_NS));
    c.issue_delay = sc_core::SC_ZERO_TIME;
    // ... but was latched.
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), SIMT_BIT | GRUG_BIT);
    write_ok(c, rdl::ENABLE_OFFSET, SIMT_BIT); // at 84 ns
    write_ok(c, rdl::ACK_OFFSET, SIMT_BIT);    // at 85 ns
    EXPECT_EQ(read_ok(c, rdl::PENDING_OFFSET), GRUG_BIT);
    sc_core::wait(sc_time(300, SC_NS) - sc_core::sc_time_stamp() + sc_time(1, SC_NS));
    EXPECT_EQ(read_ok(c, rdl::RAW_OFFSET), SIMT_BIT | GRUG_BIT);
    EXPECT_TRUE(irqc.level());
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
  ASSERT_EQ(core_view.size(), 3u);
  EXPECT_EQ(core_view[0], std::make_pair(true, sc_time(84, SC_NS)));
  EXPECT_EQ(core_view[1], std::make_pair(false, sc_time(85, SC_NS)));
  EXPECT_EQ(core_view[2], std::make_pair(true, sc_time(300, SC_NS)));
  EXPECT_EQ(stat(irqc, "irqc.simt.requests"), 2u);
  EXPECT_EQ(stat(irqc, "irqc.grug.requests"), 1u);
}

TEST(IrqController, ResetLatchesLinesThatAreHigh) {
  platform::IrqController irqc("irqc", {});
  vp_test::RegisterInitiator idle("idle");
  idle.out.bind(irqc.in);
  irqc.raise(GRUG);
  irqc.regs.reg("ENABLE").set(GRUG_BIT);
  irqc.reset();
  EXPECT_EQ(irqc.raw(), GRUG_BIT);
  EXPECT_EQ(irqc.pending(), GRUG_BIT);
  EXPECT_EQ(irqc.enabled(), 0u);
  EXPECT_FALSE(irqc.level());
  irqc.lower(GRUG);
  irqc.reset();
  EXPECT_EQ(irqc.pending(), 0u);
}

TEST(IrqController, UnknownSourceIsAnErrorNamingIt) {
  platform::IrqController irqc("irqc", {});
  try {
    irqc.raise(2);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("irqc"), std::string::npos) << what;
    EXPECT_NE(what.find("source 2"), std::string::npos) << what;
  }
  EXPECT_THROW(irqc.source_name(32), std::invalid_argument);
  EXPECT_EQ(irqc.raw(), 0u);
}

TEST(IrqController, BadAccessesAreAnsweredByTheBank) {
  platform::IrqController irqc("irqc", {});
  vp_test::RegisterInitiator cpu("cpu");
  cpu.out.bind(irqc.in);
  cpu.script = [&](vp_test::RegisterInitiator& c) {
    irqc.raise(SIMT);
    const uint64_t before = warnings();
    uint32_t v = 0;
    EXPECT_EQ(c.read(0x10, v), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(c.write(0xffc, 1), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    unsigned char byte = 1;
    EXPECT_EQ(c.access(tlm::TLM_WRITE_COMMAND, rdl::ENABLE_OFFSET, &byte, 1),
              tlm::TLM_BURST_ERROR_RESPONSE);
    unsigned char word[4] = {1, 0, 0, 0};
    EXPECT_EQ(c.access(tlm::TLM_WRITE_COMMAND, rdl::ENABLE_OFFSET + 2, word, 4),
              tlm::TLM_BURST_ERROR_RESPONSE);
    EXPECT_EQ(c.access(tlm::TLM_WRITE_COMMAND, rdl::ENABLE_OFFSET, word, 4, {0xff, 0, 0, 0}),
              tlm::TLM_BYTE_ENABLE_ERROR_RESPONSE);
    EXPECT_EQ(warnings(), before + 5);
    // None of them enabled anything.
    EXPECT_EQ(read_ok(c, rdl::ENABLE_OFFSET), 0u);
    EXPECT_FALSE(irqc.level());
  };
  sc_core::sc_start(sc_time(1, sc_core::SC_US));
}

TEST(IrqController, ConfigKeySetsTheRegisterLatency) {
  vp::Config config;
  config.set_from_string("irq_controller.register_latency=4");
  const auto p = platform::IrqControllerParams::from_config(config, sc_time(2, SC_NS));
  EXPECT_NO_THROW(config.check_unused());
  platform::IrqController irqc("irqc", p);
  EXPECT_EQ(irqc.regs.access_latency(), sc_time(8, SC_NS));
  vp::Config bad;
  bad.set_from_string("irq_controller.register_latency=lots");
  EXPECT_THROW(platform::IrqControllerParams::from_config(bad, sc_time(1, SC_NS)), vp::ConfigError);
}

} // namespace
