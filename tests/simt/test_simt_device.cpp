// The SIMT cluster as a device: a host-side driver launches kernels through the launch
// registers and sleeps until the completion interrupt; lanes reach a vp::Memory over TLM (DMI).
#include "firmware/include/platform_map.h"
#include "firmware/simt/kernel_funcs.h"
#include "models/simt/generated/simt_regs.h"
#include "models/simt/simt_device.h"
#include "tests/tlm/register_test_harness.h"
#include "tlm/memory.h"

#include <gtest/gtest.h>

#include <memory>

namespace {

namespace rdl = simt::simt_regs;
constexpr uint32_t ARGS = 0x80100000u;
constexpr uint32_t IN = 0x80101000u;
constexpr uint32_t OUT = 0x80200000u;

uint32_t input(uint32_t t) {
  return (t * 2654435761u) % 3000u;
}

struct Bench {
  vp::Memory mem;
  simt::SimtDevice dev;
  vp_test::RegisterInitiator host{"host"};
  sc_core::sc_signal<bool> irq{"irq"};
  std::shared_ptr<const cpu::ElfImage> elf;

  static vp::Memory::Params mem_params() {
    vp::Memory::Params p;
    p.timed = false;
    return p;
  }
  static simt::SimtDeviceParams dev_params(bool timed = false) {
    simt::SimtDeviceParams p;
    p.cluster.timed = timed;
    p.cluster.cores = 2;
    p.cluster.warps_per_core = 2;
    p.cluster.stack_bytes = 4096;
    p.quantum_instructions = 256;
    return p;
  }
  explicit Bench(bool timed = false) : mem("mem", mem_params()), dev("simt", dev_params(timed)) {
    dev.bus.bind(mem.in);
    host.out.bind(dev.in);
    dev.irq.bind(irq);
    elf = std::make_shared<cpu::ElfImage>(
        cpu::ElfImage::load_file(GRUG_BINARY_DIR "/firmware/simt/simt_test_kernels.elf"));
    elf->write_segments([this](uint32_t a, const uint8_t* d, uint32_t n) { mem.write(a, d, n); });
    dev.load_image(elf);
  }
  void put(uint32_t addr, uint32_t v) { mem.write(addr, &v, 4); }
  uint32_t get(uint32_t addr) {
    uint32_t v;
    mem.read(addr, &v, 4);
    return v;
  }
  /// The driver: program the launch registers, START, sleep until the interrupt.
  void launch_and_wait(vp_test::RegisterInitiator& h, const std::string& kernel, uint32_t n,
                       uint32_t irq_enable) {
    ASSERT_EQ(h.write(rdl::ENTRY_PC_OFFSET, *elf->symbol_address(kernel + "_entry")),
              tlm::TLM_OK_RESPONSE);
    h.write(rdl::ARG_PTR_OFFSET, ARGS);
    h.write(rdl::THREAD_COUNT_OFFSET, n);
    h.write(rdl::IRQ_ENABLE_OFFSET, irq_enable);
    h.write(rdl::CTRL_OFFSET, rdl::CTRL_START_MASK);
    uint32_t status = 0;
    h.read(rdl::STATUS_OFFSET, status);
    EXPECT_EQ(status, rdl::STATUS_BUSY_MASK);
    if (!irq.read())
      sc_core::wait(irq.posedge_event());
  }
};

TEST(SimtDevice, LaunchThroughRegistersCompletesWithInterrupt) {
  Bench b;
  const uint32_t n = 48;
  b.put(ARGS, IN);
  b.put(ARGS + 4, OUT);
  b.put(ARGS + 8, n);
  for (uint32_t t = 0; t < n; ++t)
    b.put(IN + 4 * t, input(t));
  bool finished = false;
  b.host.script = [&](vp_test::RegisterInitiator& h) {
    uint32_t v = 0;
    h.read(rdl::ID_OFFSET, v);
    EXPECT_EQ(v, rdl::ID_RESET);
    h.read(rdl::NUM_CORES_OFFSET, v);
    EXPECT_EQ(v, 2u);
    h.read(rdl::NUM_WARPS_OFFSET, v);
    EXPECT_EQ(v, 2u);
    h.read(rdl::WARP_SIZE_OFFSET, v);
    EXPECT_EQ(v, 16u);
    h.read(rdl::NUM_LANES_OFFSET, v);
    EXPECT_EQ(v, 8u);
    const sc_core::sc_time start = sc_core::sc_time_stamp();
    b.launch_and_wait(h, "k_all", n, rdl::IRQ_ENABLE_DONE_MASK);
    EXPECT_GT(sc_core::sc_time_stamp(), start); // the kernel took simulated time
    h.read(rdl::STATUS_OFFSET, v);
    EXPECT_EQ(v, rdl::STATUS_DONE_MASK);
    h.read(rdl::IRQ_STATUS_OFFSET, v);
    EXPECT_EQ(v, rdl::IRQ_STATUS_DONE_MASK);
    h.write(rdl::IRQ_STATUS_OFFSET, rdl::IRQ_STATUS_DONE_MASK); // acknowledge
    EXPECT_FALSE(b.irq.read());
    finished = true;
  };
  sc_core::sc_start();
  ASSERT_TRUE(finished);
  for (uint32_t t = 0; t < n; ++t) {
    uint32_t expect[KERNEL_RESULTS];
    kernel_compute(t, input(t), expect);
    for (uint32_t i = 0; i < KERNEL_RESULTS; ++i)
      ASSERT_EQ(b.get(OUT + 4 * (t * KERNEL_RESULTS + i)), expect[i]) << t << " " << i;
  }
  const auto stats = b.dev.stats().to_json();
  ASSERT_TRUE(stats.contains("simt.simt.warp_instructions")) << stats.dump(1);
  EXPECT_GT(stats.at("simt.simt.warp_instructions").at("value").get<uint64_t>(), 0u);
  EXPECT_GT(stats.at("simt.busy_cycles").at("value").get<uint64_t>(), 0u);
}

TEST(SimtDevice, TimedKernelTakesItsCyclesInSimulatedTime) {
  Bench b(true);
  b.put(ARGS + 4, OUT);
  b.put(ARGS + 8, 64);
  sc_core::sc_time took;
  b.host.script = [&](vp_test::RegisterInitiator& h) {
    const sc_core::sc_time start = sc_core::sc_time_stamp();
    b.launch_and_wait(h, "k_join", 64, rdl::IRQ_ENABLE_DONE_MASK);
    took = sc_core::sc_time_stamp() - start;
  };
  sc_core::sc_start();
  const uint64_t cycles = b.dev.cluster().kernel_cycles();
  ASSERT_GT(cycles, 0u);
  // The kernel's cycles at 1 ns, plus the register accesses around it.
  EXPECT_GE(took, sc_core::sc_time(static_cast<double>(cycles), sc_core::SC_NS));
  EXPECT_LT(took, sc_core::sc_time(static_cast<double>(cycles + 20), sc_core::SC_NS));
  for (uint32_t t = 0; t < 64; ++t)
    EXPECT_EQ(b.get(OUT + 4 * t), k_diverge_then_join(t));
}

TEST(SimtDevice, FaultIsReportedInRegistersAndInterrupts) {
  Bench b;
  b.put(ARGS + 4, OUT);
  bool finished = false;
  b.host.script = [&](vp_test::RegisterInitiator& h) {
    b.launch_and_wait(h, "k_illegal", 32, rdl::IRQ_ENABLE_FAULT_MASK);
    uint32_t v = 0;
    h.read(rdl::STATUS_OFFSET, v);
    EXPECT_EQ(v, rdl::STATUS_FAULT_MASK);
    h.read(rdl::FAULT_INFO_OFFSET, v);
    EXPECT_EQ((v & rdl::FAULT_INFO_CAUSE_MASK) >> rdl::FAULT_INFO_CAUSE_LSB,
              rdl::FAULT_INFO_CAUSE_ILLEGAL_INSTRUCTION);
    EXPECT_EQ((v & rdl::FAULT_INFO_LANE_MASK) >> rdl::FAULT_INFO_LANE_LSB, 5u);
    EXPECT_EQ((v & rdl::FAULT_INFO_WARP_MASK) >> rdl::FAULT_INFO_WARP_LSB, 0u);
    EXPECT_EQ((v & rdl::FAULT_INFO_CORE_MASK) >> rdl::FAULT_INFO_CORE_LSB, 0u);
    h.read(rdl::FAULT_PC_OFFSET, v);
    const auto* sym = b.elf->symbol_at(v);
    ASSERT_NE(sym, nullptr);
    EXPECT_EQ(sym->name, "k_illegal");
    // A new launch clears FAULT; a completed one reports DONE.
    h.write(rdl::IRQ_STATUS_OFFSET, rdl::IRQ_STATUS_FAULT_MASK);
    b.put(ARGS + 8, 32);
    b.launch_and_wait(h, "k_join", 32, rdl::IRQ_ENABLE_DONE_MASK);
    h.read(rdl::STATUS_OFFSET, v);
    EXPECT_EQ(v, rdl::STATUS_DONE_MASK);
    finished = true;
  };
  sc_core::sc_start();
  ASSERT_TRUE(finished);
  EXPECT_EQ(b.get(OUT), k_diverge_then_join(0));
}

} // namespace
