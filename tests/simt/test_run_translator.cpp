// Translated sequential runs (models/simt/run_translator.h) against the interpreter: every
// kernel run with simt.translate on and off, under both reconvergence policies, must leave the
// same memory and the same statistics, bit for bit, and fault with the same report; the
// translations must be used (runs were translated) and dropped when the code they came from
// changes.
#include "firmware/include/simt.h"
#include "firmware/isa/fp_vectors.h"
#include "firmware/isa/isa_random.h"
#include "firmware/simt/tests/kernel_funcs.h"
#include "models/simt/run_translator.h"
#include "tests/simt/run_image.h"
#include "tests/simt/small_params.h"
#include "tests/support/simt/simt_test_memory.h"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

using simt::Reconvergence;
using simt::SimtCluster;
using simt::test::SimtTestMemory;
using simt::test::small_params;

constexpr uint32_t ARGS = 0x80100000u;
constexpr uint32_t IN = 0x80101000u;
constexpr uint32_t OUT = 0x80200000u;

/// One launch of `kernel` from simt_test_kernels.elf (k_all's argument layout) with
/// simt.translate = `translate`: what it leaves behind.
struct Outcome {
  SimtCluster::State state;
  std::string report; // the fault report, if any
  std::vector<uint32_t> out;
  std::string stats;
  uint64_t translated;
};

Outcome run_test_kernel(const std::string& kernel, uint32_t threads, bool translate,
                        uint64_t max_instructions = 0,
                        Reconvergence policy = Reconvergence::IPDOM) {
  auto p = small_params(policy);
  p.translate = translate;
  p.max_instructions = max_instructions;
  SimtTestMemory mem(4u << 20, p.thread_slots() * p.stack_bytes);
  const auto elf = std::make_shared<const cpu::ElfImage>(
      cpu::ElfImage::load_file(GRUG_BINARY_DIR "/firmware/simt/tests/simt_test_kernels.elf"));
  mem.load(*elf);
  SimtCluster cluster(p, mem, nullptr);
  cluster.load_image(elf);
  for (uint32_t t = 0; t < threads; ++t)
    mem.write32(IN + 4 * t, t < 8 ? t : (t * 2654435761u) % 5000);
  const uint32_t words = threads * KERNEL_RESULTS + 16;
  for (uint32_t i = 0; i < words; ++i)
    mem.write32(OUT + 4 * i, 0xa5a5a5a5u);
  mem.write32(ARGS + 0, IN);
  mem.write32(ARGS + 4, OUT);
  mem.write32(ARGS + 8, threads);
  cluster.launch(*elf->symbol_address(kernel + "_entry"), ARGS, threads);
  cluster.run_to_completion();
  Outcome o{cluster.state(),
            cluster.fault() ? cluster.fault()->report.to_string() : "",
            {},
            "",
            cluster.translated_runs()};
  for (uint32_t i = 0; i < words; ++i)
    o.out.push_back(mem.read32(OUT + 4 * i));
  o.stats = cluster.stats().to_json().dump();
  return o;
}

TEST(TranslatedRuns, TestKernelsLeaveWhatTheInterpreterLeaves) {
  if (!simt::RunTranslator::available())
    GTEST_SKIP() << "no translation on this host";
  for (const auto policy : {Reconvergence::IPDOM, Reconvergence::MINSP_PC})
    for (const char* kernel : {"k_all", "k_identity"}) {
      const Outcome a = run_test_kernel(kernel, 100, true, 0, policy);
      const Outcome b = run_test_kernel(kernel, 100, false, 0, policy);
      const std::string what =
          std::string(kernel) + (policy == Reconvergence::IPDOM ? "" : " minsp_pc");
      ASSERT_EQ(a.state, SimtCluster::State::DONE) << what << ": " << a.report;
      ASSERT_EQ(b.state, SimtCluster::State::DONE) << what << ": " << b.report;
      EXPECT_GT(a.translated, 0u) << what;
      EXPECT_EQ(b.translated, 0u) << what;
      EXPECT_EQ(a.out, b.out) << what;
      EXPECT_EQ(a.stats, b.stats) << what;
    }
}

TEST(TranslatedRuns, FaultsAreReportedAsTheInterpreterReportsThem) {
  if (!simt::RunTranslator::available())
    GTEST_SKIP() << "no translation on this host";
  // A load of an unmapped address, a stack overflow and a bus error (in or after translated
  // code: it gives up and the interpreter finds the fault), an illegal word, the limit.
  for (const char* kernel :
       {"k_bad_load", "k_stack_overflow", "k_bus_error", "k_illegal", "k_runaway"}) {
    const uint64_t limit = std::string(kernel) == "k_runaway" ? 5000 : 0;
    const Outcome a = run_test_kernel(kernel, 32, true, limit);
    const Outcome b = run_test_kernel(kernel, 32, false, limit);
    ASSERT_EQ(a.state, SimtCluster::State::FAULT) << kernel;
    EXPECT_EQ(a.report, b.report) << kernel;
    EXPECT_EQ(a.out, b.out) << kernel;
    EXPECT_EQ(a.stats, b.stats) << kernel;
  }
}

/// An image of firmware/simt/tests run with translation on and off (run_image's arguments).
void expect_image_as_interpreted(const std::string& image, uint32_t threads, uint32_t results,
                                 uint32_t words) {
  for (const auto policy : {Reconvergence::IPDOM, Reconvergence::MINSP_PC}) {
    const std::string what = image + (policy == Reconvergence::IPDOM ? "" : " minsp_pc");
    const auto a =
        simt::test::run_image(image, policy, false, threads, results, words, 0xa5a5a5a5u, true);
    const auto b =
        simt::test::run_image(image, policy, false, threads, results, words, 0xa5a5a5a5u, false);
    ASSERT_TRUE(a.done && b.done) << what;
    EXPECT_GT(a.translated, 0u) << what;
    EXPECT_EQ(a.words, b.words) << what;
    EXPECT_EQ(a.stats, b.stats) << what;
  }
}

TEST(TranslatedRuns, IsaImagesLeaveWhatTheInterpreterLeaves) {
  if (!simt::RunTranslator::available())
    GTEST_SKIP() << "no translation on this host";
  // The random instruction bodies (loads, stores, M, diverging branches), the F and M vectors
  // (flags that differ between the lanes: the run gives up and runs again per lane), and the
  // instruction tests.
  expect_image_as_interpreted(
      "simt_isa_random", ISA_RANDOM_THREADS, 0x80200000u,
      static_cast<uint32_t>(ISA_RANDOM_STATES * sizeof(IsaRandomState) / 4));
  expect_image_as_interpreted("simt_fp_vectors", 64, 0x80200000u,
                              static_cast<uint32_t>(FPV_RECORDS * sizeof(FpvRecord) / 4));
  expect_image_as_interpreted("simt_isa_rv32im", 77, 0x80400000u, 78);
  expect_image_as_interpreted("simt_isa_fp", 77, 0x80400000u, 78);
}

/// A code page for the translator alone: a decode cache over `words` at CODE, a lane memory
/// over a test memory.
struct Bench {
  static constexpr uint32_t CODE = 0x80000000u;
  simt::SimtParams params = small_params(Reconvergence::IPDOM);
  SimtTestMemory mem{1u << 20, params.thread_slots() * params.stack_bytes};
  cpu::DecodeCache dcache{CODE, 0x1000, [this](uint32_t a, uint32_t& w) {
                            w = mem.read32(a);
                            return true;
                          }};
  simt::LaneMemory lm{params, mem, dcache};
  simt::RunTranslator tr{lm, dcache};
  bool refused = false; ///< the last run's store could not be staged

  explicit Bench(const std::vector<uint32_t>& words) {
    for (size_t i = 0; i < words.size(); ++i)
      mem.write32(CODE + 4 * static_cast<uint32_t>(i), words[i]);
  }
  /// Runs the translation of the `len` words at CODE on `lanes`; its return value.
  uint32_t run(uint32_t len, std::vector<cpu::HartState>& lanes, simt::RunTranslator::Run** out) {
    simt::RunTranslator::Run& r = tr.find(CODE, len, dcache.lookup(CODE));
    *out = &r;
    if (!r.count)
      return ~0u;
    std::vector<cpu::HartState*> state;
    std::vector<uint32_t> slot;
    for (size_t i = 0; i < lanes.size(); ++i) {
      state.push_back(&lanes[i]);
      slot.push_back(static_cast<uint32_t>(i));
    }
    simt::RunLanes a{state.data(),
                     slot.data(),
                     tr.save_table(),
                     tr.segment_table(),
                     lm.layout().pages,
                     tr.store_table(),
                     static_cast<uint32_t>(lanes.size()),
                     0};
    const uint32_t gave_up = r.code(&a);
    refused = a.store_refused != 0;
    return gave_up;
  }
};

// addi a0, a0, 1 / slli a1, a0, 3 / sub a2, a1, a0 (a2 = 7 (a0 + 1)) / addi a3, a2, 5
constexpr uint32_t ADDI_A0 = 0x00150513u, SLLI_A1 = 0x00351593u, SUB_A2 = 0x40a58633u,
                   ADDI_A3 = 0x00560693u;
constexpr uint32_t ADDI_A0_2 = 0x00250513u; // addi a0, a0, 2
constexpr uint32_t LW_A1 = 0x00052583u;     // lw a1, 0(a0)
constexpr uint32_t ADDI_A2 = 0x00158613u;   // addi a2, a1, 1
constexpr uint32_t SW_A2 = 0x00c72023u;     // sw a2, 0(a4)
constexpr uint32_t DATA = 0x80010000u;

/// Maps the page of `addr` directly (translated code reads only the lane memory's DMI pages:
/// the interpreter's first access maps them).
void map_page(Bench& b, uint32_t addr) {
  b.lm.begin_insn(false);
  uint32_t v = 0;
  simt::LaneMemory::Lane lane{b.lm, 0};
  ASSERT_EQ(lane.load<uint32_t>(addr, v), cpu::MemStatus::OK);
  b.lm.end_insn();
}

TEST(TranslatedRuns, LanesRunTheTranslationAndItIsDroppedWhenItsCodeChanges) {
  if (!simt::RunTranslator::available())
    GTEST_SKIP() << "no translation on this host";
  Bench b({ADDI_A0, SLLI_A1, SUB_A2, ADDI_A3});
  std::vector<cpu::HartState> lanes(5);
  for (uint32_t i = 0; i < lanes.size(); ++i)
    lanes[i].x[10] = 10 * i;
  simt::RunTranslator::Run* r = nullptr;
  ASSERT_EQ(b.run(4, lanes, &r), 0u);
  EXPECT_EQ(r->count, 4u);
  EXPECT_EQ(r->saved, 4u); // a0, a1, a2, a3
  for (uint32_t i = 0; i < lanes.size(); ++i) {
    EXPECT_EQ(lanes[i].x[10], 10 * i + 1) << i;
    EXPECT_EQ(lanes[i].x[11], 8 * (10 * i + 1)) << i;
    EXPECT_EQ(lanes[i].x[12], 7 * (10 * i + 1)) << i;
    EXPECT_EQ(lanes[i].x[13], 7 * (10 * i + 1) + 5) << i;
  }
  EXPECT_EQ(b.tr.translated(), 1u);
  // Found again; a store of the same word changes no code and keeps it.
  b.mem.write32(Bench::CODE, ADDI_A0);
  b.dcache.on_store(Bench::CODE, 4);
  ASSERT_EQ(b.run(4, lanes, &r), 0u);
  EXPECT_EQ(b.tr.translated(), 1u);
  // A new word: translated again, from the new code.
  b.mem.write32(Bench::CODE, ADDI_A0_2);
  b.dcache.on_store(Bench::CODE, 4);
  ASSERT_EQ(b.run(4, lanes, &r), 0u);
  EXPECT_EQ(b.tr.translated(), 2u);
  for (uint32_t i = 0; i < lanes.size(); ++i)
    EXPECT_EQ(lanes[i].x[10], 10 * i + 4) << i; // + 1, + 1, + 2
  // Shorter than MIN_LENGTH: interpreted.
  EXPECT_EQ(b.run(simt::RunTranslator::MIN_LENGTH - 1, lanes, &r), ~0u);
  EXPECT_EQ(r->count, 0u);
}

TEST(TranslatedRuns, ALaneThatCannotGoOnGivesUpWithTheRegistersItWillOverwriteSaved) {
  if (!simt::RunTranslator::available())
    GTEST_SKIP() << "no translation on this host";
  // addi a0, a0, 1 / lw a1, 0(a0) / addi a2, a1, 1 / addi a3, a2, 5: lane 2's a0 + 1 is
  // misaligned.
  Bench b({ADDI_A0, LW_A1, ADDI_A2, ADDI_A3});
  std::vector<cpu::HartState> lanes(4);
  for (uint32_t i = 0; i < lanes.size(); ++i) {
    lanes[i].x[10] = i == 2 ? DATA + 1 : DATA + 3; // + 1: aligned but in lane 2
    lanes[i].x[11] = 100 + i;
    lanes[i].x[12] = 200 + i;
  }
  b.mem.write32(DATA + 4, 0x12345678u);
  map_page(b, DATA);
  simt::RunTranslator::Run* r = nullptr;
  EXPECT_EQ(b.run(4, lanes, &r), 3u); // 1 + the lane that gave up
  ASSERT_EQ(r->saved, 4u);
  // Lanes 0 and 1 ran it; each lane saved a0, a1, a2, a3 as they were before it started.
  for (uint32_t i = 0; i < 2; ++i) {
    EXPECT_EQ(lanes[i].x[11], 0x12345678u) << i;
    EXPECT_EQ(lanes[i].x[13], 0x12345679u + 5) << i;
  }
  const uint32_t* save = b.tr.save_table();
  for (uint32_t i = 0; i < 3; ++i) {
    EXPECT_EQ(save[i * 4 + 1], 100 + i) << i; // (in the order of first writes: a0, a1, a2, a3)
    EXPECT_EQ(save[i * 4 + 2], 200 + i) << i;
  }
  EXPECT_EQ(lanes[3].x[11], 103u); // not reached
  // The segment of each lane that loaded (a direct-path segment number).
  const uint32_t seg = (DATA + 4) >> __builtin_ctz(b.params.segment_bytes);
  EXPECT_EQ(b.tr.segment_table()[0], seg);
  EXPECT_EQ(b.tr.segment_table()[1], seg);
}

TEST(TranslatedRuns, TheStoreThatEndsARunIsStagedNotWritten) {
  if (!simt::RunTranslator::available())
    GTEST_SKIP() << "no translation on this host";
  // addi a0 / slli a1 / sub a2 / sw a2, 0(a4): each lane stages its a2 for its a4.
  Bench b({ADDI_A0, SLLI_A1, SUB_A2, SW_A2});
  map_page(b, DATA);
  std::vector<cpu::HartState> lanes(3);
  for (uint32_t i = 0; i < lanes.size(); ++i) {
    lanes[i].x[10] = i;
    lanes[i].x[14] = DATA + 8 * i;
  }
  simt::RunTranslator::Run* r = nullptr;
  ASSERT_EQ(b.run(4, lanes, &r), 0u);
  EXPECT_EQ(r->count, 4u);
  EXPECT_EQ(r->store_size, 4u);
  EXPECT_FALSE(b.refused);
  const simt::StagedStore* st = b.tr.store_table();
  for (uint32_t i = 0; i < lanes.size(); ++i) {
    EXPECT_EQ(b.mem.read32(DATA + 8 * i), 0u) << i; // not written: staged
    EXPECT_EQ(st[i].paddr, DATA + 8 * i) << i;
    EXPECT_EQ(st[i].value, 7 * (i + 1)) << i;
  }
  // Written by the lane memory, lane after lane, one transaction (one 64-byte segment).
  EXPECT_EQ(b.lm.replay_store(st, 3, 4), 1u);
  for (uint32_t i = 0; i < lanes.size(); ++i)
    EXPECT_EQ(b.mem.read32(DATA + 8 * i), 7 * (i + 1)) << i;
  // A misaligned address in one lane: the others run the run, and no lane's store is taken.
  lanes[1].x[14] = DATA + 2;
  ASSERT_EQ(b.run(4, lanes, &r), 0u);
  EXPECT_TRUE(b.refused);
}

} // namespace
