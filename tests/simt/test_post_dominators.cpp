// Immediate post-dominators on small CFGs, and basic blocks / reconvergence points of
// hand-assembled functions (branches, loops, calls, returns, jump tables).
#include "models/simt/post_dominators.h"
#include "models/simt/reconvergence_table.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace {

using simt::immediate_post_dominators;
using simt::NO_NODE;
using Succ = std::vector<std::vector<uint32_t>>;

TEST(PostDominators, DiamondJoinsAtTheMerge) {
  // 0 -> {1, 2} -> 3 -> exit(4)
  const auto ip = immediate_post_dominators(Succ{{1, 2}, {3}, {3}, {4}});
  EXPECT_EQ(ip, (std::vector<uint32_t>{3, 3, 3, 4}));
}

TEST(PostDominators, LoopExitPostDominatesTheHeader) {
  // 0 -> 1; 1 -> {2, 3}; 2 -> 1 (back edge); 3 -> exit(4)
  const auto ip = immediate_post_dominators(Succ{{1}, {2, 3}, {1}, {4}});
  EXPECT_EQ(ip, (std::vector<uint32_t>{1, 3, 1, 4}));
}

TEST(PostDominators, EarlyExitMovesReconvergenceToTheExit) {
  // 0 -> {1, 4}; 1 -> {2, 3}; 2 -> exit; 3 -> 4; 4 -> exit (5)
  const auto ip = immediate_post_dominators(Succ{{1, 4}, {2, 3}, {5}, {4}, {5}});
  EXPECT_EQ(ip, (std::vector<uint32_t>{5, 5, 5, 4, 5}));
}

TEST(PostDominators, NestedIfElseJoinsInnermostFirst) {
  // 0 -> {1, 4}; 1 -> {2, 3}; 2 -> 5; 3 -> 5; 4 -> 6; 5 -> 6; 6 -> exit (7)
  const auto ip = immediate_post_dominators(Succ{{1, 4}, {2, 3}, {5}, {5}, {6}, {6}, {7}});
  EXPECT_EQ(ip, (std::vector<uint32_t>{6, 5, 5, 5, 6, 6, 7}));
}

TEST(PostDominators, EndlessLoopHasNoPostDominator) {
  // 0 -> {1, 2}; 1 -> 1 (never leaves); 2 -> exit (3)
  const auto ip = immediate_post_dominators(Succ{{1, 2}, {1}, {3}});
  EXPECT_EQ(ip[0], 2u);
  EXPECT_EQ(ip[1], NO_NODE);
  EXPECT_EQ(ip[2], 3u);
}

TEST(PostDominators, SuccessorBeyondTheExitIsAnError) {
  EXPECT_THROW(immediate_post_dominators(Succ{{5}}), std::invalid_argument);
}

// Minimal RV32I encoders for the hand-assembled functions.
uint32_t i_type(uint32_t op, uint32_t f3, uint32_t rd, uint32_t rs1, int32_t imm) {
  return (static_cast<uint32_t>(imm) << 20) | (rs1 << 15) | (f3 << 12) | (rd << 7) | op;
}
uint32_t addi(uint32_t rd, uint32_t rs1, int32_t imm) {
  return i_type(0x13, 0, rd, rs1, imm);
}
uint32_t jalr(uint32_t rd, uint32_t rs1, int32_t imm) {
  return i_type(0x67, 0, rd, rs1, imm);
}
uint32_t beq(uint32_t rs1, uint32_t rs2, int32_t off) {
  const auto o = static_cast<uint32_t>(off);
  return (((o >> 12) & 1) << 31) | (((o >> 5) & 0x3f) << 25) | (rs2 << 20) | (rs1 << 15) |
         (((o >> 1) & 0xf) << 8) | (((o >> 11) & 1) << 7) | 0x63;
}
uint32_t jal(uint32_t rd, int32_t off) {
  const auto o = static_cast<uint32_t>(off);
  return (((o >> 20) & 1) << 31) | (((o >> 1) & 0x3ff) << 21) | (((o >> 11) & 1) << 20) |
         (((o >> 12) & 0xff) << 12) | (rd << 7) | 0x6f;
}
constexpr uint32_t RET = 0x00008067; // jalr x0, 0(ra)
constexpr uint32_t BASE = 0x80001000u;

TEST(ReconvergenceTable, IfElseReconvergesAtTheJoin) {
  simt::ReconvergenceTable t;
  t.add_function("f", BASE, {beq(10, 0, 12), addi(11, 11, 1), jal(0, 8), addi(11, 11, 2), RET}, {});
  EXPECT_EQ(t.reconvergence_pc(BASE), BASE + 16);
  ASSERT_EQ(t.functions().size(), 1u);
  EXPECT_EQ(t.block_starts(0), (std::vector<uint32_t>{BASE, BASE + 4, BASE + 12, BASE + 16}));
  EXPECT_EQ(t.function_index(BASE + 8), 0);
  EXPECT_EQ(t.function_index(BASE + 20), -1);
}

TEST(ReconvergenceTable, CallsFallThroughAndReturnsLeave) {
  // 0: beq a0, x0, +12 ; 4: jal ra, far (a call) ; 8: ret ; 12: addi ; 16: ret
  simt::ReconvergenceTable t;
  t.add_function("g", BASE, {beq(10, 0, 12), jal(1, 0x400), RET, addi(11, 11, 2), RET}, {});
  // Both sides return: they reconverge only at the function's exit.
  EXPECT_EQ(t.reconvergence_pc(BASE), simt::RPC_RETURN);
  // The call does not end its block: the block of the call falls through to the ret.
  EXPECT_EQ(t.block_starts(0), (std::vector<uint32_t>{BASE, BASE + 4, BASE + 12}));
}

TEST(ReconvergenceTable, LoopBranchReconvergesAtTheLoopExit) {
  // 0: addi ; 4: beq a0, a1, +12 (exit loop) ; 8: addi a0, a0, 1 ; 12: jal x0, -8 ; 16: ret
  simt::ReconvergenceTable t;
  t.add_function("loop", BASE, {addi(10, 0, 0), beq(10, 11, 12), addi(10, 10, 1), jal(0, -8), RET},
                 {});
  EXPECT_EQ(t.reconvergence_pc(BASE + 4), BASE + 16);
}

TEST(ReconvergenceTable, TailCallsToOneCalleeReconvergeAtItsEntry) {
  // 0: beq a0, x0, +12 ; 4: addi ; 8: j callee ; 12: addi ; 16: j callee (both tail calls)
  const uint32_t callee = BASE + 0x100;
  simt::ReconvergenceTable t;
  t.add_function(
      "tc", BASE,
      {beq(10, 0, 12), addi(10, 10, 1), jal(0, 0x100 - 8), addi(10, 10, 2), jal(0, 0x100 - 16)},
      {});
  EXPECT_EQ(t.reconvergence_pc(BASE), callee);
}

TEST(ReconvergenceTable, JumpTableTargetsComeFromDataWords) {
  // 0: jalr x0, 0(a5) through a table of {8, 16}; 4: unreachable ; 8: addi ; 12: j 20 ;
  // 16: addi ; 20: ret
  const std::vector<uint32_t> code{jalr(0, 15, 0), addi(10, 0, 9), addi(10, 0, 1),
                                   jal(0, 8),      addi(10, 0, 2), RET};
  simt::ReconvergenceTable with;
  with.add_function("sw", BASE, code, {BASE + 8, BASE + 16, 0x12345678u});
  EXPECT_EQ(with.reconvergence_pc(BASE), BASE + 20);
  EXPECT_EQ(with.functions()[0].jump_tables, 1u);
  EXPECT_EQ(with.functions()[0].unresolved, 0u);
  // Without a table the indirect jump reconverges conservatively at the exit.
  simt::ReconvergenceTable without;
  without.add_function("sw", BASE, code, {});
  EXPECT_EQ(without.reconvergence_pc(BASE), simt::RPC_RETURN);
  EXPECT_EQ(without.functions()[0].unresolved, 1u);
}

TEST(ReconvergenceTable, ThreadExitEndsABlock) {
  EXPECT_TRUE(simt::is_thread_exit(0x7c001073));  // csrw 0x7c0, zero
  EXPECT_FALSE(simt::is_thread_exit(0x30001073)); // csrw mstatus, zero
  EXPECT_TRUE(simt::is_return(RET));
  EXPECT_FALSE(simt::is_return(jalr(0, 15, 0)));
}

} // namespace
