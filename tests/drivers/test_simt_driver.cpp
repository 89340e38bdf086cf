/// The SIMT launch driver and the interrupt-controller driver (firmware/drivers) on the
/// platform: firmware/tests/test_simt_driver.c runs on the host core and launches its own
/// kernels on the real SIMT cluster; its UART report and the platform's statistics agree with
/// what the program did. The fake-block program covers what the cluster cannot produce.

#include "firmware/drivers/simt_driver.h"
#include "models/cpu/elf_image.h"
#include "models/host/host_core.h"
#include "models/platform/elf_run.h"
#include "models/simt/generated/simt_regs.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace {

// The driver's fault causes are the register map's (the C header generator drops enums).
namespace rdl = simt::simt_regs;
static_assert(SIMT_FAULT_NONE == rdl::FAULT_INFO_CAUSE_NONE);
static_assert(SIMT_FAULT_ILLEGAL_INSTRUCTION == rdl::FAULT_INFO_CAUSE_ILLEGAL_INSTRUCTION);
static_assert(SIMT_FAULT_MISALIGNED == rdl::FAULT_INFO_CAUSE_MISALIGNED);
static_assert(SIMT_FAULT_ACCESS_FAULT == rdl::FAULT_INFO_CAUSE_ACCESS_FAULT);
static_assert(SIMT_FAULT_BUS_ERROR == rdl::FAULT_INFO_CAUSE_BUS_ERROR);
static_assert(SIMT_FAULT_LIMIT == rdl::FAULT_INFO_CAUSE_LIMIT);
static_assert(SIMT_FAULT_ECALL == rdl::FAULT_INFO_CAUSE_ECALL);

std::string elf_path(const std::string& name) {
  return std::string(GRUG_BINARY_DIR) + "/firmware/tests/" + name + ".elf";
}

platform::ElfRunResult run(const std::string& name, std::initializer_list<const char*> sets) {
  platform::ElfRunOptions o;
  o.elf_path = elf_path(name);
  o.config.set_from_string("host.max_instructions=20000000");
  o.config.set_from_string("simt.max_instructions=5000000");
  o.config.set_from_string("uart.echo_stdout=false");
  for (const char* set : sets)
    o.config.set_from_string(set);
  return platform::run_elf(o);
}

void expect_exit_zero(const platform::ElfRunResult& r) {
  ASSERT_EQ(r.stop, host::HostCore::Stop::EXIT) << (r.fault ? r.fault->to_string() : "");
  EXPECT_EQ(r.exit_code, 0) << "check " << r.exit_code << " failed: " << r.uart_text;
}

/// The value of the first of `keys` present (the SIMT stats move from simt.simt.* to simt.*).
uint64_t stat(const platform::ElfRunResult& r, std::initializer_list<const char*> keys) {
  for (const char* key : keys)
    if (r.stats.contains(key))
      return r.stats.at(key).at("value").get<uint64_t>();
  ADD_FAILURE() << "none of the stats keys is present, first " << *keys.begin();
  return 0;
}

/// What both modes must show: the UART report and the statistics of the program's 10 launches
/// (2 faulting, 2 polled with the device's interrupt off), the GrUG error its handler took, and
/// every completion kept from the trap handler.
void check_run(const platform::ElfRunResult& r) {
  expect_exit_zero(r);
  const cpu::ElfImage elf = cpu::ElfImage::load_file(elf_path("test_simt_driver"));
  const auto illegal = elf.symbol_address("k_illegal_insn");
  const auto bad_load = elf.symbol_address("k_bad_load_insn");
  ASSERT_TRUE(illegal && bad_load);
  const std::string& uart = r.uart_text;
  EXPECT_NE(uart.find("simt geometry: 4 cores x 2 warps x 16 threads, 8 lanes, 128 slots\n"),
            std::string::npos)
      << uart;
  EXPECT_NE(uart.find(fmt::format("fault: ILLEGAL_INSTRUCTION core 1 warp 1 lane 3 pc {:#010x}\n",
                                  *illegal)),
            std::string::npos)
      << uart;
  EXPECT_NE(
      uart.find(fmt::format("fault: ACCESS_FAULT core 1 warp 1 lane 3 pc {:#010x}\n", *bad_load)),
      std::string::npos)
      << uart;
  for (const char* line : {"square: 512 + 37 threads ok\n", "busy and masked: ok\n",
                           "grug interrupt during the wait: ok\n"})
    EXPECT_NE(uart.find(line), std::string::npos) << line;

  // The START written while busy launched nothing.
  EXPECT_EQ(stat(r, {"simt.launches", "simt.simt.kernels"}), 10u);
  EXPECT_EQ(stat(r, {"simt.faults", "simt.simt.faults"}), 2u);
  EXPECT_EQ(stat(r, {"irq_controller.simt.requests"}), 8u);
  EXPECT_EQ(stat(r, {"irq_controller.simt.acks"}), 9u); // one more: the ACK while the line was high
  // One trap: the GrUG error. The SIMT completions woke wfi without entering the handler.
  EXPECT_EQ(stat(r, {"host.interrupts"}), 1u);
  EXPECT_EQ(stat(r, {"irq_controller.grug.requests"}), 1u);
  EXPECT_EQ(stat(r, {"grug.errors"}), 1u);
  EXPECT_GT(stat(r, {"host.sleep_cycles"}), 0u);
}

TEST(SimtDriver, OnTheRealCluster) {
  check_run(run("test_simt_driver", {"simt.cores=4", "simt.warps_per_core=2"}));
}

TEST(SimtDriver, OnTheRealClusterTimed) {
  check_run(
      run("test_simt_driver", {"simt.cores=4", "simt.warps_per_core=2", "platform.mode=timed"}));
}

TEST(SimtDriver, ErrorPathsOnAFakeBlock) {
  const platform::ElfRunResult r = run("test_simt_driver_fake", {});
  expect_exit_zero(r);
  EXPECT_EQ(stat(r, {"simt.launches", "simt.simt.kernels"}), 0u);
}

} // namespace
