// The SIMT cluster as a device: a host-side driver launches kernels through the launch
// registers and sleeps until the completion interrupt; lanes reach a vp::Memory over TLM (DMI).
#include "firmware/simt/tests/kernel_funcs.h"
#include "models/simt/generated/simt_regs.h"
#include "models/simt/simt_device.h"
#include "tests/support/register_initiator.h"
#include "tests/support/simt/timed_rig.h"
#include "tlm/memory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace rdl = simt::simt_regs;
constexpr uint32_t ARGS = 0x80100000u;
constexpr uint32_t IN = 0x80101000u;
constexpr uint32_t OUT = 0x80200000u;

uint32_t input(uint32_t t) {
  return (t * 2654435761u) % 3000u;
}

std::shared_ptr<const cpu::ElfImage> test_kernels() {
  return std::make_shared<const cpu::ElfImage>(
      cpu::ElfImage::load_file(GRUG_BINARY_DIR "/firmware/simt/tests/simt_test_kernels.elf"));
}

struct Bench {
  vp::Memory mem;
  simt::SimtDevice dev;
  vp_test::RegisterInitiator host{"host"};
  sc_core::sc_signal<bool> irq{"irq"};
  std::shared_ptr<const cpu::ElfImage> elf = test_kernels();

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
  ASSERT_TRUE(stats.contains("simt.warp_instructions")) << stats.dump(1);
  EXPECT_GT(stats.at("simt.warp_instructions").at("value").get<uint64_t>(), 0u);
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

namespace {

using simt::test::TimedRig;

/// A timed rig whose `quanta.size()` SIMT devices of 2 cores x 2 warps contend for a memory of
/// two modules, each with its own quantum and interleaving window (`interleave[i]`; the
/// default when not given), with `elf` loaded.
std::unique_ptr<TimedRig> timed_rig(const std::shared_ptr<const cpu::ElfImage>& elf,
                                    const std::vector<uint64_t>& quanta,
                                    const std::vector<uint64_t>& interleave = {}) {
  vp::Memory::Params mem;
  mem.size = 0x10000000u;
  mem.modules = 2; // few modules: contention between the cores
  std::vector<simt::SimtDeviceParams> devices;
  for (size_t i = 0; i < quanta.size(); ++i) {
    auto p = Bench::dev_params(true);
    p.quantum_cycles = quanta[i];
    if (i < interleave.size())
      p.cluster.interleave_cycles = interleave[i];
    devices.push_back(p);
  }
  auto rig = std::make_unique<TimedRig>(mem, devices);
  for (auto& d : rig->devs)
    d->load_image(elf);
  return rig;
}

/// Runs k_all on device i of `rig` from a fresh memory; returns its cycles and mean load
/// latency.
std::pair<uint64_t, double> run_k_all(TimedRig& rig, const cpu::ElfImage& elf, size_t i,
                                      uint32_t n) {
  rig.load(elf);
  rig.write32(ARGS, IN);
  rig.write32(ARGS + 4, OUT);
  rig.write32(ARGS + 8, n);
  for (uint32_t t = 0; t < n; ++t)
    rig.write32(IN + 4 * t, input(t));
  rig.launch_and_wait(i, *elf.symbol_address("k_all_entry"), ARGS, n, rdl::IRQ_ENABLE_DONE_MASK);
  rig.acknowledge(i, rdl::IRQ_STATUS_DONE_MASK);
  for (uint32_t t = 0; t < n; ++t) {
    uint32_t expect[KERNEL_RESULTS];
    kernel_compute(t, input(t), expect);
    for (uint32_t k = 0; k < KERNEL_RESULTS; ++k)
      EXPECT_EQ(rig.read32(OUT + 4 * (t * KERNEL_RESULTS + k)), expect[k]) << t << " " << k;
  }
  const auto& c = rig.devs[i]->cluster();
  return {c.kernel_cycles(), c.kernel().mean_load_latency()};
}

} // namespace

// Timed lane memory goes through the bus and the banked memory: with a quantum of one cycle
// every core advances in lockstep (the reference, deterministic); the default quantum stays
// close to it under contention (measured: +1.2 % cycles, +1.3 % mean load latency; docs/simt.md).
TEST(SimtDevice, OneCycleQuantumIsDeterministicAndTheDefaultStaysClose) {
  const auto elf = test_kernels();
  const auto rig = timed_rig(elf, {1, 1, simt::SimtDeviceParams::DEFAULT_QUANTUM_CYCLES});
  std::pair<uint64_t, double> ref1, ref2, def;
  rig->host.script = [&](vp_test::RegisterInitiator&) {
    ref1 = run_k_all(*rig, *elf, 0, 64);
    ref2 = run_k_all(*rig, *elf, 1, 64);
    def = run_k_all(*rig, *elf, 2, 64);
  };
  sc_core::sc_start();
  EXPECT_EQ(ref1.first, ref2.first);
  EXPECT_EQ(ref1.second, ref2.second);
  // Contention: loads wait longer than an unloaded segment read (bus 3 + memory 100 + 7).
  EXPECT_GT(ref1.second, 110.0);
  EXPECT_NEAR(double(def.first), double(ref1.first), 0.08 * double(ref1.first));
  EXPECT_NEAR(def.second, ref1.second, 0.03 * ref1.second);
  std::printf("k_all 64 threads: q=1 %llu cycles, load latency %.2f; q=%llu %llu cycles, %.2f\n",
              static_cast<unsigned long long>(ref1.first), ref1.second,
              static_cast<unsigned long long>(simt::SimtDeviceParams::DEFAULT_QUANTUM_CYCLES),
              static_cast<unsigned long long>(def.first), def.second);
  // Every transaction reached the memory: its module statistics saw the lanes' bytes.
  const auto stats = rig->mem.stats().to_json();
  EXPECT_GT(stats["mem.module0.bytes_read"]["value"].get<uint64_t>(), 0u);
}

// Interleaving: with a long quantum, the cores that run a window apart still reach the shared
// memory nearly in time order when they interleave every cycle, so the run stays close to the
// one-cycle quantum's; without interleaving (each core runs the whole quantum in turn) it is
// further off.
TEST(SimtDevice, InterleavedCoresStayCloseToTheOneCycleQuantum) {
  const auto elf = test_kernels();
  const auto rig = timed_rig(elf, {1, 4096, 4096}, {1, 4096, 1});
  std::pair<uint64_t, double> ref, whole, interleaved;
  rig->host.script = [&](vp_test::RegisterInitiator&) {
    ref = run_k_all(*rig, *elf, 0, 64);
    whole = run_k_all(*rig, *elf, 1, 64);
    interleaved = run_k_all(*rig, *elf, 2, 64);
  };
  sc_core::sc_start();
  const auto err = [&](double v, double r) { return std::fabs(v / r - 1.0); };
  std::printf("k_all 64 threads, quantum 4096: load latency %.2f whole, %.2f interleaved, %.2f "
              "at quantum 1; cycles %llu, %llu, %llu\n",
              whole.second, interleaved.second, ref.second,
              static_cast<unsigned long long>(whole.first),
              static_cast<unsigned long long>(interleaved.first),
              static_cast<unsigned long long>(ref.first));
  EXPECT_LT(err(interleaved.second, ref.second), 0.01);
  EXPECT_LT(err(double(interleaved.first), double(ref.first)), 0.01);
  EXPECT_LT(err(interleaved.second, ref.second), err(whole.second, ref.second));
}

// Functional mode: the lanes' DMI traffic is reported to the memory once per coalesced
// transaction, so its region and module byte counts are those of the kernel's accesses.
TEST(SimtDevice, DmiTrafficIsAccountedInTheMemoryStats) {
  Bench b;
  b.dev.account_dmi_to(b.mem, 0);
  b.mem.label_region("out", OUT, 0x1000);
  b.put(ARGS + 4, OUT);
  b.put(ARGS + 8, 32);
  b.host.script = [&](vp_test::RegisterInitiator& h) {
    b.launch_and_wait(h, "k_join", 32, rdl::IRQ_ENABLE_DONE_MASK);
  };
  sc_core::sc_start();
  EXPECT_EQ(b.get(OUT), k_diverge_then_join(0));
  const auto stats = b.mem.stats().to_json();
  // k_join stores 2 x 32 words into OUT: one 64-byte span per warp store, nothing read there.
  EXPECT_EQ(stats["mem.regions.out.bytes_written"]["value"].get<uint64_t>(), 256u);
  EXPECT_EQ(stats["mem.regions.out.bytes_read"]["value"].get<uint64_t>(), 0u);
  uint64_t module_bytes = 0;
  for (uint32_t m = 0; m < b.mem.params().modules; ++m)
    module_bytes +=
        stats["mem.module" + std::to_string(m) + ".bytes_written"]["value"].get<uint64_t>();
  EXPECT_GE(module_bytes, 256u);                               // plus the stacks
  EXPECT_EQ(stats["mem.writes"]["value"].get<uint64_t>(), 0u); // no b_transport: DMI
}
