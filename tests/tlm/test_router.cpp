/// Router: address map, errors, translation, DMI both ways, debug transport, contention and
/// per-initiator stats, with stimulus initiators and probe targets on real sockets.

#include "tests/tlm/stream_initiator.h"
#include "tlm/log.h"
#include "tlm/memory.h"
#include "tlm/router.h"

#include <gtest/gtest.h>
#include <tlm_utils/simple_target_socket.h>

#include <array>
#include <cstring>
#include <string>

using sc_core::SC_NS;
using sc_core::sc_time;
using vp::Router;
using vp_test::ScriptInitiator;

namespace {

const sc_time CYCLE(1, SC_NS); // NOLINT(readability-identifier-naming): a constant

/// A target that records what it sees, answers without delay and grants DMI to its 4 KiB.
class ProbeTarget : public sc_core::sc_module {
public:
  tlm_utils::simple_target_socket<ProbeTarget> in;
  std::array<unsigned char, 4096> storage{};
  uint64_t last_address = ~uint64_t{0};
  unsigned last_length = 0;
  unsigned calls = 0;
  /// Offsets at or above this one answer TLM_COMMAND_ERROR_RESPONSE.
  uint64_t error_from = ~uint64_t{0};

  explicit ProbeTarget(const sc_core::sc_module_name& name) : sc_core::sc_module(name), in("in") {
    in.register_b_transport(this, &ProbeTarget::b_transport);
    in.register_transport_dbg(this, &ProbeTarget::transport_dbg);
    in.register_get_direct_mem_ptr(this, &ProbeTarget::get_direct_mem_ptr);
  }
  void invalidate(uint64_t lo, uint64_t hi) { in->invalidate_direct_mem_ptr(lo, hi); }

private:
  void b_transport(tlm::tlm_generic_payload& tx, sc_time&) {
    ++calls;
    last_address = tx.get_address();
    last_length = tx.get_data_length();
    tx.set_response_status(tx.get_address() >= error_from ? tlm::TLM_COMMAND_ERROR_RESPONSE
                                                          : tlm::TLM_OK_RESPONSE);
  }
  unsigned transport_dbg(tlm::tlm_generic_payload& tx) {
    last_address = tx.get_address();
    last_length = tx.get_data_length();
    return tx.get_data_length();
  }
  bool get_direct_mem_ptr(tlm::tlm_generic_payload&, tlm::tlm_dmi& dmi) {
    dmi.set_dmi_ptr(storage.data());
    dmi.set_start_address(0);
    dmi.set_end_address(storage.size() - 1);
    dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_READ_WRITE);
    return true;
  }
};

Router::Params shared_bus(uint32_t width, uint32_t latency) {
  Router::Params p;
  p.width_bytes = width;
  p.latency_cycles = latency;
  p.crossbar = false;
  return p;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

uint64_t counter(vp::StatGroup& g, const std::string& path) {
  const auto* c = dynamic_cast<const vp::Counter*>(g.find(path));
  EXPECT_NE(c, nullptr) << path;
  return c ? c->value() : 0;
}

} // namespace

TEST(Router, OverlapIsAnErrorNamingBothRegionsAndRanges) {
  Router bus("bus", shared_bus(8, 1));
  ProbeTarget uart("uart"), irq("irq");
  bus.map("uart", 0x1000'1000, 0x1000, uart.in);
  try {
    bus.map("irq", 0x1000'1800, 0x1000, irq.in);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_TRUE(contains(what, "'irq' [0x10001800, 0x100027ff]")) << what;
    EXPECT_TRUE(contains(what, "'uart' [0x10001000, 0x10001fff]")) << what;
  }
  EXPECT_THROW(bus.map("zero", 0x2000'0000, 0, irq.in), std::invalid_argument);
  EXPECT_THROW(bus.map("wrap", ~uint64_t{0} - 4, 16, irq.in), std::invalid_argument);
  bus.map("irq", 0x1000'2000, 0x1000, irq.in); // adjacent is fine
  EXPECT_EQ(bus.regions().size(), 2u);
}

TEST(Router, UnmappedAddressIsAnAddressErrorWithOneLogLine) {
  Router bus("bus", shared_bus(8, 1));
  ProbeTarget uart("uart");
  ScriptInitiator cpu("cpu");
  bus.map("uart", 0x1000'1000, 0x1000, uart.in);
  cpu.out.bind(bus.initiator_socket("cpu0"));
  auto& log = vp::Log::get();
  log.set_console_level(vp::LogLevel::ERROR);
  log.reset_counts();
  cpu.script = [&](ScriptInitiator& c) {
    uint32_t v = 0;
    sc_time d;
    EXPECT_EQ(c.access(false, 0x5000'0000, &v, 4, d), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(log.count(vp::LogLevel::WARNING), 1u);
    EXPECT_EQ(c.access(true, 0x1000'1FFE, &v, 4, d), tlm::TLM_ADDRESS_ERROR_RESPONSE);
    EXPECT_EQ(log.count(vp::LogLevel::WARNING), 2u);
    EXPECT_EQ(c.debug(false, 0x5000'0000, &v, 4), 0u);
    tlm::tlm_dmi dmi;
    EXPECT_FALSE(c.dmi(0x5000'0000, dmi));
    EXPECT_EQ(dmi.get_start_address(), 0x1000'2000u); // the whole hole is denied
    EXPECT_EQ(dmi.get_end_address(), ~uint64_t{0});
  };
  sc_core::sc_start();
  EXPECT_EQ(uart.calls, 0u);
  EXPECT_EQ(counter(bus.stats(), "cpu0.errors"), 2u);
  EXPECT_EQ(counter(bus.stats(), "cpu0.requests"), 2u);
}

// An error the target answers counts in the initiator's errors like an unmapped address does;
// the transaction still counts as a request, a read or write and its bytes.
TEST(Router, TargetErrorResponsesCountPerInitiator) {
  Router bus("bus", shared_bus(8, 1));
  ProbeTarget regs("regs");
  regs.error_from = 0x100;
  ScriptInitiator cpu("cpu"), dma("dma");
  bus.map("regs", 0x1000'0000, 0x1000, regs.in);
  cpu.out.bind(bus.initiator_socket("cpu0"));
  dma.out.bind(bus.initiator_socket("dma"));
  vp::Log::get().set_console_level(vp::LogLevel::ERROR);
  cpu.script = [&](ScriptInitiator& c) {
    uint32_t v = 0;
    sc_time d;
    EXPECT_EQ(c.access(true, 0x1000'0100, &v, 4, d), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(c.access(false, 0x1000'0200, &v, 4, d), tlm::TLM_COMMAND_ERROR_RESPONSE);
    EXPECT_EQ(c.access(false, 0x1000'0000, &v, 4, d), tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(c.access(false, 0x5000'0000, &v, 4, d), tlm::TLM_ADDRESS_ERROR_RESPONSE);
  };
  dma.script = [&](ScriptInitiator& c) {
    uint32_t v = 0;
    sc_time d;
    EXPECT_EQ(c.access(false, 0x1000'0004, &v, 4, d), tlm::TLM_OK_RESPONSE);
  };
  sc_core::sc_start();
  EXPECT_EQ(regs.calls, 4u);
  EXPECT_EQ(counter(bus.stats(), "cpu0.errors"), 3u);
  EXPECT_EQ(counter(bus.stats(), "cpu0.requests"), 4u);
  EXPECT_EQ(counter(bus.stats(), "cpu0.writes"), 1u);
  EXPECT_EQ(counter(bus.stats(), "cpu0.reads"), 2u);
  EXPECT_EQ(counter(bus.stats(), "dma.errors"), 0u);
  EXPECT_EQ(counter(bus.stats(), "dma.requests"), 1u);
}

TEST(Router, TargetSeesTheOffsetWithinItsRegion) {
  Router bus("bus", shared_bus(8, 1));
  ProbeTarget uart("uart"), regs("regs");
  ScriptInitiator cpu("cpu");
  bus.map("uart", 0x1000'1000, 0x1000, uart.in);
  bus.map("regs_lo", 0x1002'0000, 0x100, regs.in);
  bus.map("regs_hi", 0x1003'0000, 0x100, regs.in, 0x800); // second window of the same target
  cpu.out.bind(bus.initiator_socket("cpu0"));
  cpu.script = [&](ScriptInitiator& c) {
    uint32_t v = 0;
    sc_time d;
    EXPECT_EQ(c.access(true, 0x1000'1004, &v, 4, d), tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(uart.last_address, 0x4u);
    EXPECT_EQ(c.last_address_after, 0x1000'1004u); // restored for the initiator
    EXPECT_EQ(c.access(false, 0x1002'00FC, &v, 4, d), tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(regs.last_address, 0xFCu);
    EXPECT_EQ(c.access(false, 0x1003'0010, &v, 4, d), tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(regs.last_address, 0x810u);
    uint8_t buf[64];
    EXPECT_EQ(c.debug(false, 0x1003'00F0, buf, 64), 16u); // clipped at the region end
    EXPECT_EQ(regs.last_address, 0x8F0u);
    EXPECT_EQ(regs.last_length, 16u);
  };
  sc_core::sc_start();
  EXPECT_EQ(uart.calls, 1u);
  EXPECT_EQ(regs.calls, 2u);
}

TEST(Router, DmiPointersAndRangesAreTranslatedBothWays) {
  Router bus("bus", shared_bus(8, 1));
  vp::Memory::Params mp;
  mp.size = uint64_t{1} << 30;
  mp.timed = false;
  vp::Memory dram("dram", mp);
  ProbeTarget probe("probe");
  ScriptInitiator cpu("cpu"), dma("dma");
  bus.map("dram", 0x8000'0000, mp.size, dram.in);
  bus.map("window", 0x2000'0000, 0x400, probe.in, 0x800);
  cpu.out.bind(bus.initiator_socket("cpu0"));
  dma.out.bind(bus.initiator_socket("dma"));
  cpu.script = [&](ScriptInitiator& c) {
    tlm::tlm_dmi dmi;
    ASSERT_TRUE(c.dmi(0x8001'2345, dmi));
    EXPECT_EQ(dmi.get_start_address(), 0x8001'0000u);
    EXPECT_EQ(dmi.get_end_address(), 0x8001'FFFFu);
    const uint32_t w = 0x600DF00D;
    std::memcpy(dmi.get_dmi_ptr() + 0x2344, &w, 4);
    uint32_t r = 0;
    sc_time d;
    EXPECT_EQ(c.access(false, 0x8001'2344, &r, 4, d), tlm::TLM_OK_RESPONSE);
    EXPECT_EQ(r, w);

    tlm::tlm_dmi win;
    ASSERT_TRUE(c.dmi(0x2000'0010, win));
    EXPECT_EQ(win.get_start_address(), 0x2000'0000u); // the target offered [0, 0xfff]
    EXPECT_EQ(win.get_end_address(), 0x2000'03FFu);
    EXPECT_EQ(win.get_dmi_ptr(), probe.storage.data() + 0x800);

    probe.invalidate(0x900, 0x2000);
    dram.set_timed(true);
  };
  sc_core::sc_start();
  for (const ScriptInitiator* in : {&cpu, &dma}) {
    ASSERT_EQ(in->invalidations.size(), 2u);
    EXPECT_EQ(in->invalidations[0].first, 0x2000'0100u);
    EXPECT_EQ(in->invalidations[0].second, 0x2000'03FFu);
    EXPECT_EQ(in->invalidations[1].first, 0x8000'0000u);
    EXPECT_EQ(in->invalidations[1].second, 0x8000'0000u + mp.size - 1);
  }
}

TEST(Router, ConcurrentInitiatorsQueueOnTheBus) {
  // 8 bytes/cycle, 2 cycles latency: a 32-byte write holds the bus 4 cycles.
  Router bus("bus", shared_bus(8, 2));
  ProbeTarget a("a"), b("b");
  ScriptInitiator cpu0("cpu0"), cpu1("cpu1");
  bus.map("a", 0x0, 0x1000, a.in);
  bus.map("b", 0x1000, 0x1000, b.in);
  cpu0.out.bind(bus.initiator_socket("cpu0"));
  cpu1.out.bind(bus.initiator_socket("cpu1"));
  sc_time d0, d1, lone;
  cpu0.script = [&](ScriptInitiator& c) {
    uint8_t buf[32] = {};
    sc_time d;
    c.access(true, 0x10, buf, 32, d);
    d0 = d;
    sc_core::wait(100, SC_NS);
    d = sc_core::SC_ZERO_TIME;
    c.access(false, 0x10, buf, 4, d); // alone on the bus
    lone = d;
  };
  cpu1.script = [&](ScriptInitiator& c) {
    uint8_t buf[32] = {};
    sc_time d;
    c.access(true, 0x1010, buf, 32, d); // same cycle, other target: still one shared bus
    d1 = d;
  };
  sc_core::sc_start();
  // Which one goes first is SystemC's process order (the same on every run).
  EXPECT_EQ(std::min(d0, d1), CYCLE * (3 + 2));
  EXPECT_EQ(std::max(d0, d1), CYCLE * (7 + 2));
  EXPECT_EQ(lone, CYCLE * 2);
  EXPECT_EQ(counter(bus.stats(), "cpu0.requests"), 2u);
  EXPECT_EQ(counter(bus.stats(), "cpu0.writes"), 1u);
  EXPECT_EQ(counter(bus.stats(), "cpu0.reads"), 1u);
  EXPECT_EQ(counter(bus.stats(), "cpu0.bytes"), 36u);
  EXPECT_EQ(counter(bus.stats(), "cpu1.bytes"), 32u);
  const auto* q0 = dynamic_cast<const vp::Histogram*>(bus.stats().find("cpu0.queue_cycles"));
  const auto* q1 = dynamic_cast<const vp::Histogram*>(bus.stats().find("cpu1.queue_cycles"));
  ASSERT_TRUE(q0 && q1);
  EXPECT_EQ(q0->count(), 2u);
  EXPECT_EQ(q1->count(), 1u);
  EXPECT_EQ(q0->sum() + q1->sum(), 4.0); // the second 32-byte write waited 4 cycles
  EXPECT_TRUE(bus.stats().to_json().contains("bus.cpu1.queue_cycles"));
}

TEST(Router, CrossbarQueuesOnlyOnTheSameTarget) {
  Router::Params p = shared_bus(8, 1);
  p.crossbar = true;
  Router bus("bus", p);
  ProbeTarget a("a"), b("b");
  ScriptInitiator cpu0("cpu0"), cpu1("cpu1"), cpu2("cpu2");
  bus.map("a", 0x0, 0x1000, a.in);
  bus.map("b", 0x1000, 0x1000, b.in);
  cpu0.out.bind(bus.initiator_socket("cpu0"));
  cpu1.out.bind(bus.initiator_socket("cpu1"));
  cpu2.out.bind(bus.initiator_socket("cpu2"));
  sc_time d[3];
  auto script = [&](int i, uint64_t addr) {
    return [&, i, addr](ScriptInitiator& c) {
      uint8_t buf[16] = {};
      sc_time t;
      c.access(false, addr, buf, 16, t);
      d[i] = t;
    };
  };
  cpu0.script = script(0, 0x100);
  cpu1.script = script(1, 0x1100);
  cpu2.script = script(2, 0x200);
  sc_core::sc_start();
  EXPECT_EQ(d[0], CYCLE * 2); // 2 beats, latency 1
  EXPECT_EQ(d[1], CYCLE * 2); // other target: in parallel
  EXPECT_EQ(d[2], CYCLE * 4); // queued behind cpu0 on target a
}

TEST(Router, RejectsBadParameters) {
  Router::Params p = shared_bus(0, 1);
  EXPECT_THROW(Router("bad", p), std::invalid_argument);
  vp::Config cfg;
  cfg.set_from_string("bus.latency_cycles=0");
  try {
    Router::params_from(cfg, "bus", CYCLE);
    ADD_FAILURE() << "no exception";
  } catch (const vp::ConfigError& e) {
    EXPECT_TRUE(contains(e.what(), "bus: latency_cycles")) << e.what();
  }
  vp::Config defaults;
  const Router::Params d = Router::params_from(defaults, "bus", CYCLE * 2);
  EXPECT_EQ(d.width_bytes, 64u);
  EXPECT_TRUE(d.crossbar);
  EXPECT_EQ(d.cycle, CYCLE * 2);
  EXPECT_TRUE(defaults.is_declared("bus.width_bytes"));
}

TEST(Router, UnloadedPathAddsBusThenMemoryLatency) {
  Router::Params p; // defaults: 64 bytes/cycle crossbar, 2 cycles
  Router bus("bus", p);
  vp::Memory::Params mp;
  mp.latency_cycles = 37;
  vp::Memory dram("dram", mp);
  ScriptInitiator cpu("cpu");
  bus.map("dram", 0x8000'0000, mp.size, dram.in);
  cpu.out.bind(bus.initiator_socket("cpu0"));
  sc_time word, lines;
  cpu.script = [&](ScriptInitiator& c) {
    uint8_t buf[128] = {};
    sc_time d;
    EXPECT_EQ(c.access(false, 0x8000'1000, buf, 4, d), tlm::TLM_OK_RESPONSE);
    word = d;
    sc_core::wait(1, sc_core::SC_US);
    d = sc_core::SC_ZERO_TIME;
    EXPECT_EQ(c.access(false, 0x8000'2000, buf, 128, d), tlm::TLM_OK_RESPONSE);
    lines = d;
  };
  sc_core::sc_start();
  EXPECT_EQ(word, CYCLE * (2 + 37));
  // 2 bus beats, then two modules in parallel with 8 beats each.
  EXPECT_EQ(lines, CYCLE * (1 + 2 + 37 + 7));
}

// Attribution: an untagged transaction carries its socket's tag to the target (and loses it
// afterwards); a tagged one (a core behind a shared port) counts under its socket and under
// its own group, in the router and in the memory, with its latency.
TEST(Router, AttributesTransactionsToTheirInitiatorTags) {
  vp::StatGroup stats("sys");
  Router bus("bus", Router::Params{}, &stats);
  vp::Memory::Params mp;
  mp.latency_cycles = 20;
  vp::Memory dram("dram", mp, &stats);
  ScriptInitiator cluster("cluster");
  bus.map("dram", 0, mp.size, dram.in);
  cluster.out.bind(bus.initiator_socket("cluster"));
  vp::InitiatorTag core1("cluster.core1");
  bool tag_cleared = false;
  cluster.script = [&](ScriptInitiator& c) {
    uint8_t buf[64] = {};
    sc_time d;
    EXPECT_EQ(c.access(false, 0x1000, buf, 4, d), tlm::TLM_OK_RESPONSE); // untagged
    tlm::tlm_generic_payload tx;
    tx.set_command(tlm::TLM_WRITE_COMMAND);
    tx.set_address(0x2000);
    tx.set_data_ptr(buf);
    tx.set_data_length(64);
    tx.set_streaming_width(64);
    tx.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
    for (int i = 0; i < 3; ++i) {
      vp::InitiatorTag::Scope scope(tx, &core1);
      d = sc_core::SC_ZERO_TIME;
      c.out->b_transport(tx, d);
      EXPECT_EQ(vp::InitiatorTag::of(tx), &core1);
    }
    tag_cleared = vp::InitiatorTag::of(tx) == nullptr;
    tx.set_address(0x9'0000'0000); // unmapped: an error under the tag too
    vp::InitiatorTag::Scope scope(tx, &core1);
    c.out->b_transport(tx, d);
  };
  sc_core::sc_start();
  EXPECT_TRUE(tag_cleared);
  EXPECT_EQ(counter(stats, "bus.cluster.requests"), 5u);
  EXPECT_EQ(counter(stats, "bus.cluster.core1.requests"), 4u);
  EXPECT_EQ(counter(stats, "bus.cluster.core1.writes"), 3u);
  EXPECT_EQ(counter(stats, "bus.cluster.core1.bytes"), 3u * 64);
  EXPECT_EQ(counter(stats, "bus.cluster.core1.errors"), 1u);
  EXPECT_EQ(counter(stats, "bus.cluster.errors"), 1u);
  EXPECT_EQ(counter(stats, "dram.initiators.cluster.requests"), 1u); // the socket's own tag
  EXPECT_EQ(counter(stats, "dram.initiators.cluster.bytes_read"), 4u);
  EXPECT_EQ(counter(stats, "dram.initiators.cluster.core1.requests"), 3u);
  EXPECT_EQ(counter(stats, "dram.initiators.cluster.core1.bytes_written"), 3u * 64);
  const auto* lat = dynamic_cast<const vp::Histogram*>(stats.find("bus.cluster.latency_cycles"));
  ASSERT_NE(lat, nullptr);
  EXPECT_EQ(lat->count(), 4u);   // the unmapped one never reached a target
  EXPECT_EQ(lat->min(), 2 + 20); // bus latency, then the memory's
}
