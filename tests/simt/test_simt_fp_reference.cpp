// The F and M differential vectors (firmware/isa/fp_vectors.h) on SIMT lanes, record for
// record against QEMU's softfloat (tests/support/fp_reference.h): thread t runs vectors t,
// t + threads, ... of every group, so each warp instruction's lanes hold different operands
// (and raise different flags: the lanes' shared host-flag path and its per-lane fallback).
// Both reconvergence policies; timed mode too, with a partial last warp.
#include "tests/simt/run_image.h"
#include "tests/support/fp_reference.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

constexpr uint32_t RECORDS = 0x80200000u;

void run_on_lanes(simt::Reconvergence policy, bool timed, uint32_t threads) {
  const std::vector<FpvRecord> reference = test::fp_reference_records();
  const simt::test::ImageRun r =
      simt::test::run_image("simt_fp_vectors", policy, timed, threads, RECORDS,
                            static_cast<uint32_t>(FPV_RECORDS * sizeof(FpvRecord) / 4));
  ASSERT_TRUE(r.done);
  const std::vector<FpvRecord> got = r.as<FpvRecord>();
  const std::string diff = test::compare_fp_records(reference, got, "SIMT lanes");
  EXPECT_TRUE(diff.empty()) << diff;
  EXPECT_GT(r.kernel.divergences, 0u); // the operand classes diverge the lanes
}

TEST(SimtFpReference, LanesMatchQemuIpdom) {
  run_on_lanes(simt::Reconvergence::IPDOM, false, 64);
}
TEST(SimtFpReference, LanesMatchQemuMinSpPcTimed) {
  run_on_lanes(simt::Reconvergence::MINSP_PC, true, 77);
}

} // namespace
