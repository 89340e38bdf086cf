// The F and M differential vectors (firmware/tests/fp_vectors.h) on SIMT lanes, record for
// record against QEMU's softfloat (tests/support/fp_reference.h): thread t runs vectors t,
// t + threads, ... of every group, so each warp instruction's lanes hold different operands
// (and raise different flags: the lanes' shared host-flag path and its per-lane fallback).
// Both reconvergence policies; timed mode too, with a partial last warp.
#include "models/simt/simt_cluster.h"
#include "tests/simt/simt_test_memory.h"
#include "tests/support/fp_reference.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

namespace {

constexpr uint32_t RECORDS = 0x80200000u;

void run_on_lanes(simt::Reconvergence policy, bool timed, uint32_t threads) {
  const std::vector<FpvRecord> reference = test::fp_reference_records();
  simt::SimtParams p = simt::test::small_params(policy);
  p.timed = timed;
  simt::test::SimtTestMemory mem(8u << 20, p.thread_slots() * p.stack_bytes);
  auto elf = std::make_shared<const cpu::ElfImage>(
      cpu::ElfImage::load_file(GRUG_BINARY_DIR "/firmware/simt/simt_fp_vectors.elf"));
  mem.load(*elf);
  simt::SimtCluster cluster(p, mem, nullptr);
  cluster.load_image(elf);
  std::vector<FpvRecord> got(FPV_RECORDS, FpvRecord{0xa5a5a5a5u, 0xa5a5a5a5u});
  const uint32_t words = static_cast<uint32_t>(got.size() * sizeof(FpvRecord) / 4);
  for (uint32_t w = 0; w < words; ++w)
    mem.write32(RECORDS + 4 * w, 0xa5a5a5a5u);
  cluster.launch(elf->entry(), RECORDS, threads);
  cluster.run_to_completion();
  ASSERT_EQ(cluster.state(), simt::SimtCluster::State::DONE)
      << (cluster.fault() ? cluster.fault()->report.to_string() : "");
  for (uint32_t w = 0; w < words; ++w) {
    const uint32_t v = mem.read32(RECORDS + 4 * w);
    (w & 1 ? got[w / 2].flags : got[w / 2].result) = v;
  }
  const std::string diff = test::compare_fp_records(reference, got, "SIMT lanes");
  EXPECT_TRUE(diff.empty()) << diff;
  EXPECT_GT(cluster.kernel().divergences, 0u); // the operand classes diverge the lanes
}

TEST(SimtFpReference, LanesMatchQemuIpdom) {
  run_on_lanes(simt::Reconvergence::IPDOM, false, 64);
}
TEST(SimtFpReference, LanesMatchQemuMinSpPcTimed) {
  run_on_lanes(simt::Reconvergence::MINSP_PC, true, 77);
}

} // namespace
