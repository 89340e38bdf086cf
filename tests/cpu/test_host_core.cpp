/// The host core on the platform: the project's instruction tests pass, faults are reported
/// with hart, pc, instruction and symbol, wfi sleeps until the interrupt.

#include "models/host/host_core.h"
#include "models/platform/elf_run.h"
#include "models/platform/platform.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace {

std::string firmware(const std::string& name) {
  return std::string(GRUG_BINARY_DIR) + "/firmware/tests/" + name + ".elf";
}

platform::ElfRunResult run(const std::string& name, uint64_t max_instructions = 10'000'000) {
  platform::ElfRunOptions o;
  o.elf_path = firmware(name);
  o.config.set_from_string("host.max_instructions=" + std::to_string(max_instructions));
  o.config.set_from_string("uart.echo_stdout=false");
  return platform::run_elf(o);
}

void expect_passes(const std::string& name) {
  const platform::ElfRunResult r = run(name);
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT) << (r.fault ? r.fault->to_string() : "");
  EXPECT_EQ(r.exit_code, 0) << name << ": check " << r.exit_code << " failed";
  EXPECT_GT(r.instructions, 10u);
}

TEST(HostFirmware, Rv32im) {
  expect_passes("test_rv32im");
}
TEST(HostFirmware, FloatingPoint) {
  expect_passes("test_fp");
}
TEST(HostFirmware, CsrsAndTraps) {
  expect_passes("test_traps");
}

TEST(HostFirmware, PrintfOnUartAndTohostExit) {
  const platform::ElfRunResult r = run("test_hello");
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT);
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.uart_text, "hello 42 grug 3.25\n");
  EXPECT_EQ(r.stats.at("host.instructions").at("value").get<uint64_t>(), r.instructions);
}

TEST(HostFaults, IllegalInstructionReport) {
  const platform::ElfRunResult r = run("fault_illegal");
  ASSERT_EQ(r.stop, host::HostCore::Stop::FAULT);
  ASSERT_TRUE(r.fault);
  EXPECT_EQ(r.fault->kind, "illegal instruction");
  EXPECT_EQ(r.fault->core, "host hart 0");
  EXPECT_EQ(r.fault->where, "write_hartid+0x4");
  EXPECT_EQ(r.fault->disasm, "csrrw zero, mhartid, zero");
  EXPECT_EQ(r.fault->tval, 0xf1401073u);
  const std::string text = r.fault->to_string();
  EXPECT_NE(text.find("mtvec = 0"), std::string::npos) << text;
}

TEST(HostFaults, UnmappedLoadReport) {
  const platform::ElfRunResult r = run("fault_load");
  ASSERT_TRUE(r.fault);
  EXPECT_EQ(r.fault->kind, "load access fault");
  EXPECT_EQ(r.fault->tval, 0x20000000u);
  EXPECT_EQ(r.fault->where.rfind("main+", 0), 0u) << r.fault->where;
  EXPECT_NE(r.fault->detail.find("unmapped"), std::string::npos) << r.fault->detail;
}

TEST(HostFaults, DoubleFaultReport) {
  const platform::ElfRunResult r = run("fault_double");
  ASSERT_TRUE(r.fault);
  EXPECT_EQ(r.fault->where, "bad_handler");
  EXPECT_NE(r.fault->detail.find("double fault"), std::string::npos) << r.fault->detail;
  EXPECT_NE(r.fault->detail.find("mcause 11"), std::string::npos) << r.fault->detail;
}

TEST(HostFaults, RunawayStopsAtTheLimit) {
  const platform::ElfRunResult r = run("fault_runaway", 50'000);
  EXPECT_EQ(r.stop, host::HostCore::Stop::LIMIT);
  EXPECT_EQ(r.instructions, 50'000u);
  ASSERT_TRUE(r.fault);
  EXPECT_EQ(r.fault->kind, "instruction limit reached");
  EXPECT_EQ(r.fault->where.rfind("main", 0), 0u) << r.fault->where;
}

/// Raises the external interrupt line at 10 us.
SC_MODULE(IrqSource) {
  sc_core::sc_signal<bool> line{"line"};
  SC_CTOR(IrqSource) {
    SC_THREAD(raise);
  }
  void raise() {
    wait(10, sc_core::SC_US);
    line.write(true);
  }
};

TEST(HostCore, WfiSleepsUntilTheInterrupt) {
  auto elf = std::make_shared<cpu::ElfImage>(cpu::ElfImage::load_file(firmware("test_interrupt")));
  vp::Config config;
  vp::StatGroup stats("");
  platform::Platform soc("platform", config, stats);
  host::HostCore& core = soc.host;
  IrqSource irq("irq");
  core.irq_in.bind(irq.line);
  soc.load_host_program(elf);
  sc_core::sc_start();
  ASSERT_EQ(core.stop_reason(), host::HostCore::Stop::EXIT)
      << (core.fault_report() ? core.fault_report()->to_string() : "");
  EXPECT_EQ(core.exit_code(), 0);
  EXPECT_GE(sc_core::sc_time_stamp(), sc_core::sc_time(10, sc_core::SC_US));
  EXPECT_LT(core.instructions(), 2000u); // it slept rather than spun
}

TEST(HostCore, ParamsFromConfig) {
  vp::Config config;
  config.set_from_string("host.quantum_ns=250");
  config.set_from_string("host.max_instructions=1234");
  const auto p = host::HostCore::Params::from_config(config, sc_core::sc_time(2, sc_core::SC_NS));
  EXPECT_EQ(p.quantum, sc_core::sc_time(250, sc_core::SC_NS));
  EXPECT_EQ(p.max_instructions, 1234u);
  EXPECT_EQ(p.clock_period, sc_core::sc_time(2, sc_core::SC_NS));
  vp::Config bad;
  bad.set_from_string("host.quantum_ns=0");
  EXPECT_THROW(host::HostCore::Params::from_config(bad, sc_core::sc_time(1, sc_core::SC_NS)),
               vp::ConfigError);
}

} // namespace
