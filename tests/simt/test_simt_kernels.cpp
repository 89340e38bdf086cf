// C kernels with lane-dependent control flow on the functional SIMT cluster: every lane's
// results must equal the same C compiled natively, under both reconvergence policies; code
// after a join runs at full efficiency; faults stop the kernel with a report.
#include "firmware/include/simt.h"
#include "firmware/simt/tests/kernel_funcs.h"
#include "models/simt/generated/simt_regs.h"
#include "models/simt/grug_accel.h"
#include "models/simt/simt_cluster.h"
#include "models/simt/simt_device.h"
#include "tests/simt/small_params.h"
#include "tests/support/simt/cluster_rig.h"
#include "tests/support/simt/simt_test_memory.h"
#include "tlm/config.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <set>
#include <string>
#include <utility>

namespace {

using simt::SimtCluster;
using simt::test::SimtTestMemory;
using simt::test::small_params;

constexpr uint32_t ARGS = 0x80100000u;
constexpr uint32_t IN = 0x80101000u;
constexpr uint32_t OUT = 0x80200000u;
constexpr uint32_t SENTINEL = 0xa5a5a5a5u;

/// An image of firmware/simt/tests on the cluster, with 4 MiB of DRAM.
struct Rig : simt::test::ClusterRig {
  explicit Rig(const simt::SimtParams& p, const std::string& image = "simt_test_kernels.elf")
      : ClusterRig(p,
                   std::make_shared<const cpu::ElfImage>(
                       cpu::ElfImage::load_file(GRUG_BINARY_DIR "/firmware/simt/tests/" + image)),
                   4u << 20) {}
  uint32_t entry(const std::string& kernel) const {
    const auto a = elf->symbol_address(kernel + "_entry");
    EXPECT_TRUE(a.has_value()) << kernel;
    return a.value_or(0);
  }
  void run(const std::string& kernel, uint32_t threads, uint32_t out_words) {
    for (uint32_t i = 0; i < out_words + 16; ++i)
      mem.write32(OUT + 4 * i, SENTINEL);
    mem.write32(ARGS + 0, IN);
    mem.write32(ARGS + 4, OUT);
    mem.write32(ARGS + 8, threads);
    cluster.launch(entry(kernel), ARGS, threads);
    cluster.run_to_completion();
  }
  const SimtCluster::FunctionProfile profile(const std::string& fn) const {
    for (const auto& f : cluster.function_profile())
      if (f.name == fn)
        return f;
    ADD_FAILURE() << "no function " << fn;
    return {};
  }
};

uint32_t input(uint32_t t) {
  uint32_t x = t * 2654435761u + 12345u; // fixed, lane-dependent values
  x ^= x >> 16;
  return t < 8 ? t : x % 5000;
}

void expect_all_lanes_match_native(simt::Reconvergence policy) {
  Rig rig(small_params(policy));
  const uint32_t n = 100; // > 64 thread slots (a second wave), not a multiple of 16
  for (uint32_t t = 0; t < n; ++t)
    rig.mem.write32(IN + 4 * t, input(t));
  rig.run("k_all", n, n * KERNEL_RESULTS);
  ASSERT_EQ(rig.cluster.state(), SimtCluster::State::DONE)
      << (rig.cluster.fault() ? rig.cluster.fault()->report.to_string() : "");
  for (uint32_t t = 0; t < n; ++t) {
    uint32_t expect[KERNEL_RESULTS];
    kernel_compute(t, input(t), expect);
    for (uint32_t i = 0; i < KERNEL_RESULTS; ++i)
      ASSERT_EQ(rig.mem.read32(OUT + 4 * (t * KERNEL_RESULTS + i)), expect[i])
          << "thread " << t << " result " << i << " input " << input(t);
  }
  // Tail lanes of the last warp never ran: nothing written past the last thread.
  EXPECT_EQ(rig.mem.read32(OUT + 4 * n * KERNEL_RESULTS), SENTINEL);
  const auto& k = rig.cluster.kernel();
  EXPECT_GT(k.divergences, 0u);
  // Lanes ran together at least part of the time, and some divergence cost remains.
  EXPECT_GT(k.efficiency(16), 2.0 / 16);
  EXPECT_LT(k.efficiency(16), 1.0);
  std::printf("k_all: %llu warp instructions, efficiency %.3f, %llu transactions\n",
              static_cast<unsigned long long>(k.warp_instructions), k.efficiency(16),
              static_cast<unsigned long long>(k.transactions));
  const auto stats = rig.cluster.stats().to_json();
  EXPECT_EQ(stats["simt.lane_instructions"]["value"].get<uint64_t>(), k.lane_instructions);
  // Per kernel entry symbol.
  EXPECT_EQ(stats["simt.launches"]["value"].get<uint64_t>(), 1u);
  EXPECT_EQ(stats["simt.kernels.k_all_entry.launches"]["value"].get<uint64_t>(), 1u);
  EXPECT_EQ(stats["simt.kernels.k_all_entry.threads"]["value"].get<uint64_t>(), n);
  EXPECT_EQ(stats["simt.kernels.k_all_entry.lane_instructions"]["value"].get<uint64_t>(),
            k.lane_instructions);
  EXPECT_EQ(stats["simt.kernels.k_all_entry.cycles"]["value"].get<uint64_t>(),
            rig.cluster.kernel_cycles());
  EXPECT_DOUBLE_EQ(stats["simt.kernels.k_all_entry.efficiency"]["value"].get<double>(),
                   k.efficiency(16));
  // One completion per thread, in exit order, within the kernel's cycles.
  const auto& done = rig.cluster.completions();
  ASSERT_EQ(done.size(), n);
  EXPECT_TRUE(std::is_sorted(done.begin(), done.end()));
  EXPECT_GT(done.front(), 0u);
  EXPECT_LE(done.back(), rig.cluster.kernel_cycles());
}

// Each launch keeps its own record (totals, cycles, completions, per-function counts): two
// launches on one cluster count what the same launches count on fresh clusters.
TEST(SimtKernels, LaunchesKeepTheirOwnRecords) {
  const auto single = [](uint32_t n) {
    Rig rig(small_params(simt::Reconvergence::IPDOM));
    for (uint32_t t = 0; t < n; ++t)
      rig.mem.write32(IN + 4 * t, input(t));
    rig.run("k_all", n, n * KERNEL_RESULTS);
    const auto l = rig.cluster.launches();
    EXPECT_EQ(l.size(), 1u);
    return l.back();
  };
  const SimtCluster::LaunchRecord a = single(40), b = single(100);
  Rig rig(small_params(simt::Reconvergence::IPDOM));
  EXPECT_TRUE(rig.cluster.launches().empty());
  for (uint32_t t = 0; t < 100; ++t)
    rig.mem.write32(IN + 4 * t, input(t));
  rig.run("k_all", 40, 40 * KERNEL_RESULTS);
  rig.run("k_all", 100, 100 * KERNEL_RESULTS);
  const auto both = rig.cluster.launches();
  ASSERT_EQ(both.size(), 2u);
  for (const auto& [got, want] : {std::pair{both[0], a}, std::pair{both[1], b}}) {
    EXPECT_EQ(got.entry, rig.entry("k_all"));
    EXPECT_EQ(got.summary.threads, want.summary.threads);
    EXPECT_EQ(got.summary.warp_instructions, want.summary.warp_instructions);
    EXPECT_EQ(got.summary.lane_instructions, want.summary.lane_instructions);
    EXPECT_EQ(got.cycles, want.cycles);
    // (Completion cycles follow the order the warps ran in, which goes on from the last launch.)
    EXPECT_EQ(got.completions.size(), want.completions.size());
    EXPECT_TRUE(std::is_sorted(got.completions.begin(), got.completions.end()));
    EXPECT_LE(got.completions.back(), got.cycles);
    ASSERT_EQ(got.profile.size(), want.profile.size());
    uint64_t warp = 0;
    for (size_t i = 0; i < got.profile.size(); ++i) {
      EXPECT_EQ(got.profile[i].name, want.profile[i].name);
      EXPECT_EQ(got.profile[i].warp_instructions, want.profile[i].warp_instructions);
      EXPECT_EQ(got.profile[i].lane_instructions, want.profile[i].lane_instructions);
      warp += got.profile[i].warp_instructions;
    }
    EXPECT_EQ(warp, got.summary.warp_instructions);
  }
  EXPECT_EQ(both[0].completions, a.completions);
  EXPECT_EQ(both[1].summary.warp_instructions, rig.cluster.kernel().warp_instructions);
  EXPECT_EQ(both[1].completions, rig.cluster.completions());
}

TEST(SimtKernels, AllLanesMatchNativeUnderIpdom) {
  expect_all_lanes_match_native(simt::Reconvergence::IPDOM);
}

TEST(SimtKernels, AllLanesMatchNativeUnderMinSpPc) {
  expect_all_lanes_match_native(simt::Reconvergence::MINSP_PC);
}

TEST(SimtKernels, WithoutAnImageDivergenceReconvergesAtReturns) {
  auto p = small_params(simt::Reconvergence::IPDOM);
  SimtTestMemory mem(4u << 20, p.thread_slots() * p.stack_bytes);
  const auto elf =
      cpu::ElfImage::load_file(GRUG_BINARY_DIR "/firmware/simt/tests/simt_test_kernels.elf");
  mem.load(elf);
  SimtCluster cluster(p, mem, nullptr); // no load_image: no CFG, no symbols
  const uint32_t n = 40;
  for (uint32_t t = 0; t < n; ++t)
    mem.write32(IN + 4 * t, input(t));
  mem.write32(ARGS + 0, IN);
  mem.write32(ARGS + 4, OUT);
  mem.write32(ARGS + 8, n);
  cluster.launch(*elf.symbol_address("k_all_entry"), ARGS, n);
  cluster.run_to_completion();
  ASSERT_EQ(cluster.state(), SimtCluster::State::DONE);
  for (uint32_t t = 0; t < n; ++t) {
    uint32_t expect[KERNEL_RESULTS];
    kernel_compute(t, input(t), expect);
    for (uint32_t i = 0; i < KERNEL_RESULTS; ++i)
      ASSERT_EQ(mem.read32(OUT + 4 * (t * KERNEL_RESULTS + i)), expect[i]) << t << " " << i;
  }
  const auto prof = cluster.function_profile();
  ASSERT_EQ(prof.size(), 1u);
  EXPECT_EQ(prof[0].name, "unknown");
  EXPECT_EQ(prof[0].warp_instructions, cluster.kernel().warp_instructions);
}

/// Functional run() runs sequential runs and the conditional branches after them back to back,
/// bounded by what the policy's selection would do after each instruction. It must issue the
/// same warp instructions as slices of one instruction and as timed mode, whose step() issues
/// one at a time (MinSP-PC: through the generic branch path): on k_all, and on k_sp_rejoin for
/// MinSP-PC's priority after a write of sp.
void expect_runs_issue_as_steps(simt::Reconvergence policy) {
  const uint32_t n = 100;
  for (const auto& [image, kernel] :
       {std::pair<std::string, std::string>{"simt_test_kernels.elf", "k_all"},
        {"simt_rejoin_kernel.elf", "k_sp_rejoin"}}) {
    auto p = small_params(policy);
    Rig runs(p, image);
    p.slice_instructions = 1;
    Rig slices(p, image);
    p.timed = true;
    Rig steps(p, image);
    for (Rig* rig : {&runs, &slices, &steps}) {
      for (uint32_t t = 0; t < n; ++t)
        rig->mem.write32(IN + 4 * t, input(t));
      rig->run(kernel, n, n * KERNEL_RESULTS);
      ASSERT_EQ(rig->cluster.state(), SimtCluster::State::DONE) << kernel;
    }
    if (kernel == "k_sp_rejoin") {
      for (uint32_t t = 0; t < n; ++t)
        ASSERT_EQ(runs.mem.read32(OUT + 4 * t), 4 + (t & 1)) << t;
    }
    for (const Rig* other : {&slices, &steps}) {
      const char* what = other == &steps ? " timed" : " slices of 1";
      const auto &a = runs.cluster.kernel(), &b = other->cluster.kernel();
      EXPECT_EQ(a.warp_instructions, b.warp_instructions) << kernel << what;
      EXPECT_EQ(a.lane_instructions, b.lane_instructions) << kernel << what;
      EXPECT_EQ(a.divergences, b.divergences) << kernel << what;
      EXPECT_EQ(a.transactions, b.transactions) << kernel << what;
      const auto pa = runs.cluster.function_profile(), pb = other->cluster.function_profile();
      ASSERT_EQ(pa.size(), pb.size());
      for (size_t i = 0; i < pa.size(); ++i) {
        EXPECT_EQ(pa[i].warp_instructions, pb[i].warp_instructions)
            << kernel << what << " " << pa[i].name;
        EXPECT_EQ(pa[i].lane_instructions, pb[i].lane_instructions)
            << kernel << what << " " << pa[i].name;
      }
    }
  }
}

TEST(SimtKernels, RunsIssueAsStepsUnderIpdom) {
  expect_runs_issue_as_steps(simt::Reconvergence::IPDOM);
}

TEST(SimtKernels, RunsIssueAsStepsUnderMinSpPc) {
  expect_runs_issue_as_steps(simt::Reconvergence::MINSP_PC);
}

TEST(SimtKernels, SwitchJumpTableIsResolved) {
  Rig rig(small_params(simt::Reconvergence::IPDOM));
  bool found = false;
  for (const auto& f : rig.cluster.table().functions())
    if (f.name == "k_switch") {
      found = true;
      EXPECT_EQ(f.jump_tables, 1u);
      EXPECT_EQ(f.unresolved, 0u);
      EXPECT_GE(f.blocks, 11u); // one block per case at least
    }
  EXPECT_TRUE(found);
}

void expect_full_efficiency_after_join(simt::Reconvergence policy) {
  Rig rig(small_params(policy));
  rig.run("k_join", 32, 64);
  ASSERT_EQ(rig.cluster.state(), SimtCluster::State::DONE);
  for (uint32_t t = 0; t < 32; ++t) {
    EXPECT_EQ(rig.mem.read32(OUT + 4 * t), k_diverge_then_join(t));
    EXPECT_EQ(rig.mem.read32(OUT + 4 * (32 + t)), k_diverge_join_call(t));
  }
  // The if/elses did diverge; the calls after their joins ran with every lane.
  const auto branchy = rig.profile("k_diverge_join_call");
  EXPECT_LT(branchy.lane_instructions, branchy.warp_instructions * 16);
  const auto joined2 = rig.profile("k_joined2");
  ASSERT_GT(joined2.warp_instructions, 0u);
  EXPECT_EQ(joined2.lane_instructions, joined2.warp_instructions * 16) << "k_joined2 diverged";
  if (policy == simt::Reconvergence::IPDOM) {
    // Both sides tail-call k_joined: IPDOM reconverges at the callee's entry. (MinSP-PC runs
    // the lower pc first, and the callee lies below the caller: it runs it twice.)
    const auto joined = rig.profile("k_joined");
    ASSERT_GT(joined.warp_instructions, 0u);
    EXPECT_EQ(joined.lane_instructions, joined.warp_instructions * 16) << "k_joined diverged";
  }
}

TEST(SimtKernels, ReconvergesAtImmediatePostDominator) {
  expect_full_efficiency_after_join(simt::Reconvergence::IPDOM);
}

TEST(SimtKernels, MinSpPcReconvergesAfterJoin) {
  expect_full_efficiency_after_join(simt::Reconvergence::MINSP_PC);
}

void expect_exits_inside_a_callee(simt::Reconvergence policy) {
  Rig rig(small_params(policy));
  rig.run("k_exit_half", 32, 32);
  ASSERT_EQ(rig.cluster.state(), SimtCluster::State::DONE)
      << (rig.cluster.fault() ? rig.cluster.fault()->report.to_string() : "");
  for (uint32_t t = 0; t < 32; ++t)
    // Even threads survive and run the rest together: their active mask is 0x5555.
    EXPECT_EQ(rig.mem.read32(OUT + 4 * t), t & 1 ? SENTINEL : t * 7 + 1 + 0x5555u) << t;
}

TEST(SimtKernels, ExitOnOneSideReconvergesTheOthersAtTheReturn) {
  expect_exits_inside_a_callee(simt::Reconvergence::IPDOM);
}

TEST(SimtKernels, ExitOnOneSideUnderMinSpPc) {
  expect_exits_inside_a_callee(simt::Reconvergence::MINSP_PC);
}

// k_patch: a store rewrites a later word of its own sequential run into "ret" (a0 = t + 1), then
// the conditional branch right after the run (firmware/simt/tests/patch_kernel.c) into an addi.
TEST(SimtKernels, AStoreIntoTheRunningCodeTakesEffectAtTheNextInstruction) {
  for (const bool timed : {false, true}) {
    auto p = small_params(simt::Reconvergence::IPDOM);
    p.timed = timed;
    Rig rig(p, "simt_patch_kernel.elf");
    rig.run("k_patch", 32, 32);
    ASSERT_EQ(rig.cluster.state(), SimtCluster::State::DONE);
    for (uint32_t t = 0; t < 32; ++t)
      EXPECT_EQ(rig.mem.read32(OUT + 4 * t), t + 2) << "thread " << t << (timed ? " timed" : "");
  }
}

// The same with one thread: no later lane's store re-decodes the word after the first one wrote
// it (the decode cache hears of a store after its write, on the bus path when its segment is
// written).
TEST(SimtKernels, AStoreIntoTheRunningCodeTakesEffectWithOneLane) {
  for (const bool timed : {false, true}) {
    auto p = small_params(simt::Reconvergence::IPDOM);
    p.timed = timed;
    Rig rig(p, "simt_patch_kernel.elf");
    rig.run("k_patch", 1, 1);
    ASSERT_EQ(rig.cluster.state(), SimtCluster::State::DONE);
    EXPECT_EQ(rig.mem.read32(OUT), 2u) << (timed ? " timed" : "");
  }
}

TEST(SimtKernels, IdentityCsrsAndPrivateStacks) {
  Rig rig(small_params(simt::Reconvergence::IPDOM));
  const uint32_t n = 40;
  rig.run("k_identity", n, n * KERNEL_RESULTS);
  ASSERT_EQ(rig.cluster.state(), SimtCluster::State::DONE);
  const uint32_t sp0 = rig.mem.read32(OUT + 4 * 7);
  EXPECT_LE(sp0, SIMT_STACK_VBASE + SIMT_STACK_VSIZE);
  EXPECT_GE(sp0, SIMT_STACK_VBASE + SIMT_STACK_VSIZE - 4096);
  for (uint32_t t = 0; t < n; ++t) {
    const auto r = [&](uint32_t i) { return rig.mem.read32(OUT + 4 * (t * KERNEL_RESULTS + i)); };
    const uint32_t group = t / 16;
    EXPECT_EQ(r(0), t);
    EXPECT_EQ(r(1), t % 16);
    EXPECT_EQ(r(2), group / 2) << t; // launch warp g runs on core g % cores, slot g / cores
    EXPECT_EQ(r(3), group % 2) << t;
    EXPECT_EQ(r(4), n);
    EXPECT_EQ(r(5), 16u);
    EXPECT_EQ(r(6), group == 2 ? 0xffu : 0xffffu) << t;
    EXPECT_EQ(r(7), sp0) << "every thread sees the same virtual stack";
  }
}

TEST(SimtKernels, SameOffsetStackAccessesOfAWarpCoalesce) {
  Rig rig(small_params(simt::Reconvergence::IPDOM));
  simt::LaneMemory& lm = rig.cluster.lane_memory();
  const uint32_t top = SIMT_STACK_VBASE + SIMT_STACK_VSIZE;
  uint32_t p0 = 0, p1 = 0;
  ASSERT_TRUE(lm.translate(0, top - 4, p0));
  ASSERT_TRUE(lm.translate(1, top - 4, p1));
  EXPECT_EQ(p1, p0 + 4);
  EXPECT_FALSE(lm.translate(0, top - 4096 - 4, p0)); // below the 4 KiB stack
  // One warp instruction: 16 lanes store the same stack offset -> one 64-byte segment.
  lm.begin_insn(/*is_store=*/true);
  for (uint32_t l = 0; l < 16; ++l) {
    simt::LaneMemory::Lane lane{lm, 16 + l};
    EXPECT_EQ(lane.store<uint32_t>(top - 16, l), cpu::MemStatus::OK);
  }
  EXPECT_EQ(lm.end_insn(), 1u);
  // Strided global accesses: one transaction per distinct segment.
  lm.begin_insn(/*is_store=*/false);
  for (uint32_t l = 0; l < 16; ++l) {
    simt::LaneMemory::Lane lane{lm, l};
    uint32_t v;
    EXPECT_EQ(lane.load<uint32_t>(OUT + 32 * l, v), cpu::MemStatus::OK);
  }
  EXPECT_EQ(lm.end_insn(), 8u);
}

void expect_fault(const std::string& kernel, uint32_t cause, const std::string& text,
                  const std::string& where, uint64_t max_instructions = 0) {
  auto p = small_params(simt::Reconvergence::IPDOM);
  p.max_instructions = max_instructions;
  Rig rig(p);
  rig.run(kernel, 32, 32);
  ASSERT_EQ(rig.cluster.state(), SimtCluster::State::FAULT);
  const auto& f = *rig.cluster.fault();
  EXPECT_EQ(f.cause, cause);
  const std::string report = f.report.to_string();
  EXPECT_NE(report.find(text), std::string::npos) << report;
  EXPECT_NE(report.find("(" + where + "+0x"), std::string::npos) << report;
  EXPECT_GT(rig.cluster.kernel().warp_instructions, 0u); // statistics are kept
  EXPECT_EQ(rig.cluster.stats().to_json()["simt.faults"]["value"].get<uint64_t>(), 1u);
}

TEST(SimtFaults, IllegalInstructionNamesLaneAndFunction) {
  expect_fault("k_illegal", simt::simt_regs::FAULT_INFO_CAUSE_ILLEGAL_INSTRUCTION,
               "simt core 0 warp 0 lane 5 (thread 5): illegal instruction", "k_illegal");
}

TEST(SimtFaults, UnmappedLoadIsAnAccessFault) {
  expect_fault("k_bad_load", simt::simt_regs::FAULT_INFO_CAUSE_ACCESS_FAULT, "0x40000000",
               "k_bad_load");
}

TEST(SimtFaults, BusErrorIsReportedAsSuch) {
  expect_fault("k_bus_error", simt::simt_regs::FAULT_INFO_CAUSE_BUS_ERROR, "store access fault at",
               "k_bus_error");
}

TEST(SimtFaults, RunawayKernelHitsTheInstructionLimit) {
  expect_fault("k_runaway", simt::simt_regs::FAULT_INFO_CAUSE_LIMIT, "instruction limit reached",
               "k_runaway", 5000);
}

TEST(SimtFaults, StackOverflowIsReported) {
  expect_fault("k_stack_overflow", simt::simt_regs::FAULT_INFO_CAUSE_ACCESS_FAULT, "stack overflow",
               "k_deep");
}

TEST(SimtFaults, MisalignedEntryFaultsAtLaunch) {
  Rig rig(small_params(simt::Reconvergence::IPDOM));
  rig.cluster.launch(rig.entry("k_all") + 2, ARGS, 16);
  EXPECT_EQ(rig.cluster.state(), SimtCluster::State::FAULT);
  EXPECT_EQ(rig.cluster.fault()->cause, simt::simt_regs::FAULT_INFO_CAUSE_MISALIGNED);
}

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

/// A stand-in GrUG unit: records each request, answers a function of every lane's operands.
class FakeTrav final : public grug::TravIf {
public:
  std::vector<grug::TravRequest> requests;
  void trav(const grug::TravRequest& rq, grug::TravResponse& rs, sc_core::sc_time& d) override {
    requests.push_back(rq);
    d += sc_core::sc_time(9, sc_core::SC_NS); // 2 + 5 + cache hit + one extra lane group
    for (uint32_t l = 0; l < rq.lane_count; ++l)
      rs.group[l] = (rq.active_mask >> l) & 1 ? answer(rq.ray[l], rq.tmin[l]) : 0;
  }
  static uint32_t answer(const grug::RayRegisters& r, float tmin) {
    return bits(r.origin[0]) ^ (bits(r.origin[1]) >> 1) ^ bits(r.origin[2]) ^
           (bits(r.direction[1]) >> 3) ^ (bits(r.direction[2]) >> 5) ^ (bits(tmin) >> 7);
  }
};

TEST(SimtAccel, GrugInstructionsGoWarpWideToTheUnit) {
  Rig rig(small_params(simt::Reconvergence::IPDOM));
  FakeTrav unit;
  simt::GrugAccel accel(rig.params.thread_slots(), unit);
  rig.cluster.set_accelerator(&accel);
  rig.run("k_grug", 32, 32);
  ASSERT_EQ(rig.cluster.state(), SimtCluster::State::DONE)
      << (rig.cluster.fault() ? rig.cluster.fault()->report.to_string() : "");
  for (uint32_t t = 0; t < 32; ++t) {
    const float ft = static_cast<float>(t);
    const grug::RayRegisters ray{{ft, 2.0f * ft, -ft}, {1.0f, 0.5f, 0.25f}};
    const uint32_t expect = t % 3 ? FakeTrav::answer(ray, 0.5f * ft) : 0xffffffffu;
    EXPECT_EQ(rig.mem.read32(OUT + 4 * t), expect) << t;
  }
  // One request per warp, carrying exactly the lanes that took the branch.
  ASSERT_EQ(unit.requests.size(), 2u);
  uint32_t masks[2] = {0, 0};
  for (uint32_t t = 0; t < 32; ++t)
    if (t % 3)
      masks[t / 16] |= 1u << (t % 16);
  std::set<uint32_t> expected{masks[0], masks[1]}, seen;
  for (const auto& rq : unit.requests) {
    EXPECT_EQ(rq.lane_count, 16u);
    seen.insert(rq.active_mask);
  }
  EXPECT_EQ(seen, expected);
  EXPECT_EQ(accel.trav_requests(), 2u);
  EXPECT_EQ(accel.trav_time(), sc_core::sc_time(18, sc_core::SC_NS));
}

TEST(SimtAccel, CustomInstructionWithoutAcceleratorIsIllegal) {
  expect_fault("k_grug", simt::simt_regs::FAULT_INFO_CAUSE_ILLEGAL_INSTRUCTION,
               "no accelerator attached", "k_grug");
}

TEST(SimtParams, ConfigKeysAreCheckedAndNamed) {
  vp::Config c;
  c.set_from_string("simt.warp_size=48");
  try {
    (void)simt::SimtParams::from_config(c);
    FAIL() << "warp size 48 accepted";
  } catch (const vp::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("simt.warp_size"), std::string::npos) << e.what();
  }
  vp::Config ok;
  ok.set_from_string("simt.reconvergence=minsp_pc");
  const auto p = simt::SimtParams::from_config(ok);
  EXPECT_EQ(p.reconvergence, simt::Reconvergence::MINSP_PC);
  EXPECT_EQ(p.cores, 30u);
  EXPECT_EQ(p.warp_size, 16u);
  EXPECT_EQ(p.lanes, 8u);
}

TEST(SimtParams, DeviceKeysIncludeTimingAndAreEchoed) {
  vp::Config c;
  c.set_from_string("simt.latency.mul=5");
  c.set_from_string("simt.memory_latency=250");
  c.set_from_string("simt.cores=4");
  const auto p =
      simt::SimtDeviceParams::from_config(c, sc_core::sc_time(1, sc_core::SC_NS), /*timed=*/true);
  EXPECT_TRUE(p.cluster.timed);
  EXPECT_EQ(p.cluster.cores, 4u);
  EXPECT_EQ(p.timing.latency[static_cast<size_t>(cpu::TimingClass::MUL)], 5u);
  EXPECT_EQ(p.timing.memory_latency, 250u);
  EXPECT_EQ(p.timing.issue_cycles, 2u);
  EXPECT_NO_THROW(c.check_unused());
  const auto eff = c.effective();
  EXPECT_EQ(eff["simt"]["reconvergence"], "ipdom");
  vp::Config bad;
  bad.set_from_string("simt.quantum_instructions=0");
  EXPECT_THROW(simt::SimtDeviceParams::from_config(bad, sc_core::sc_time(1, sc_core::SC_NS)),
               vp::ConfigError);
}

} // namespace
