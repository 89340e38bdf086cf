/// The F and M differential vectors (firmware/isa/fp_vectors.h: every F operation in every
/// static and dynamic rounding mode, every M operation, 1024 operand sets each) on the host
/// core, record for record against QEMU's softfloat (tests/support/fp_reference.h).

#include "tests/cpu/host_program.h"
#include "tests/support/fp_reference.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

TEST(FpReference, HostCoreMatchesQemuOnEveryRecord) {
  const std::vector<FpvRecord> reference = test::fp_reference_records();
  const std::vector<FpvRecord> got =
      test::run_host_program<FpvRecord>("fp_vectors_host", "fpv_records", FPV_RECORDS);
  ASSERT_EQ(got.size(), size_t{FPV_RECORDS});
  const std::string diff = test::compare_fp_records(reference, got, "host core");
  EXPECT_TRUE(diff.empty()) << diff;
}

// The comparison itself: one changed result and one changed flag set are both reported, with
// the operation, the variant and the operands.
TEST(FpReference, ComparisonNamesEveryDifference) {
  std::vector<FpvRecord> reference(FPV_RECORDS, FpvRecord{0x3f800000u, 0});
  std::vector<FpvRecord> got = reference;
  EXPECT_EQ(test::compare_fp_records(reference, got, "x"), "");
  got[3 * FPV_N + 5].result ^= 1;                          // fadd.s rup (frm rne), vector 5
  got[FPV_RM_OPS * FPV_VARIANTS * FPV_N + 7].flags = 0x10; // fmin.s, vector 7
  const std::string diff = test::compare_fp_records(reference, got, "x");
  EXPECT_NE(diff.find("x: 2 of "), std::string::npos) << diff;
  EXPECT_NE(diff.find("fadd.s rup (frm rne): 1 of 1024"), std::string::npos) << diff;
  EXPECT_EQ(test::describe_fp_vector(3, 5).rfind("fadd.s rup (frm rne) vector 5: 0x", 0), 0u);
  EXPECT_NE(diff.find(test::describe_fp_vector(3, 5) + ": reference"), std::string::npos) << diff;
  EXPECT_NE(diff.find("fmin.s vector 7:"), std::string::npos) << diff;
  EXPECT_NE(diff.find("reference 0x3f800000 -, x 0x3f800000 NV"), std::string::npos) << diff;
  EXPECT_NE(diff.find("x 0x3f800001 -"), std::string::npos) << diff;
}

} // namespace
