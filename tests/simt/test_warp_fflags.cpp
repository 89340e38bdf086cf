// A warp's F operations on the host FPU share one read of the host flags per warp
// instruction (warp.cpp, LaneLoop::host_fp). Lanes with different operands raise different
// flags, some lanes round with a dynamic mode other than RNE, and one instruction writes its
// own source: every lane's results and accrued fflags must equal the scalar ISA model's
// (cpu::exec, flags accrued per operation) for the same thread. The F instructions that only
// need FS on skip its check while every live lane has FS Dirty (LaneLoop::fs_on): lanes whose
// FS is Initial or Off, or turns so by a CSR write, must still see mstatus and the illegal
// instruction as the scalar model does.
#include "firmware/include/platform_map.h"
#include "firmware/include/simt.h"
#include "models/cpu/exec.h"
#include "models/simt/simt_cluster.h"
#include "tests/simt/small_params.h"
#include "tests/support/simt/simt_test_memory.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace {

using simt::test::SimtTestMemory;
using simt::test::small_params;

constexpr uint32_t CODE = PLATFORM_DRAM_BASE;
constexpr uint32_t DATA = PLATFORM_DRAM_BASE + 0x10000u; // 4 words per thread
constexpr uint32_t OUT = PLATFORM_DRAM_BASE + 0x20000u;  // 4 KiB aligned: one lui
constexpr uint32_t THREADS = 56;                         // 3.5 warps of 16
constexpr uint32_t OUT_WORDS = 8;

// Register numbers (ABI names).
constexpr uint32_t T0 = 5, T1 = 6, T2 = 7, T3 = 28, T4 = 29, A0 = 10;
constexpr uint32_t FA0 = 10, FA1 = 11, FA2 = 12, FA3 = 13, FA4 = 14, FA5 = 15, FA6 = 16, FA7 = 17;
constexpr uint32_t DYN = 7;

uint32_t i_type(uint32_t imm, uint32_t rs1, uint32_t f3, uint32_t rd, uint32_t opcode) {
  return (imm & 0xfff) << 20 | rs1 << 15 | f3 << 12 | rd << 7 | opcode;
}
uint32_t s_type(uint32_t imm, uint32_t rs2, uint32_t rs1, uint32_t f3, uint32_t opcode) {
  return ((imm >> 5) & 0x7f) << 25 | rs2 << 20 | rs1 << 15 | f3 << 12 | (imm & 0x1f) << 7 | opcode;
}
uint32_t r_type(uint32_t f7, uint32_t rs2, uint32_t rs1, uint32_t f3, uint32_t rd, uint32_t op) {
  return f7 << 25 | rs2 << 20 | rs1 << 15 | f3 << 12 | rd << 7 | op;
}
uint32_t b_type(uint32_t imm, uint32_t rs2, uint32_t rs1, uint32_t f3) {
  return ((imm >> 12) & 1) << 31 | ((imm >> 5) & 0x3f) << 25 | rs2 << 20 | rs1 << 15 | f3 << 12 |
         ((imm >> 1) & 0xf) << 8 | ((imm >> 11) & 1) << 7 | 0x63;
}
uint32_t csrrc(uint32_t rd, uint32_t csr, uint32_t rs1) {
  return i_type(csr, rs1, 3, rd, 0x73);
}
uint32_t csrrs(uint32_t rd, uint32_t csr, uint32_t rs1) {
  return i_type(csr, rs1, 2, rd, 0x73);
}
uint32_t csrrw(uint32_t rd, uint32_t csr, uint32_t rs1) {
  return i_type(csr, rs1, 1, rd, 0x73);
}
uint32_t fp_op(uint32_t f7, uint32_t rd, uint32_t rs1, uint32_t rs2) {
  return r_type(f7, rs2, rs1, DYN, rd, 0x53);
}

/// Per thread t: FPU on, frm and two operands from DATA + 16 t, a chain of RNE-capable F
/// operations (an fdiv that overwrites its source first, while the lanes' flags still differ;
/// fadd, fmul, fmadd, fsqrt, fcvt.s.w, fsub), then the results and fflags to OUT + 32 t.
std::vector<uint32_t> program() {
  return {
      0x00002eb7u,                      // lui t4, 0x2 (mstatus.FS = Initial)
      csrrs(0, 0x300, T4),              // csrs mstatus, t4
      csrrs(T0, SIMT_CSR_THREAD_ID, 0), // t0 = thread id
      i_type(4, T0, 1, T1, 0x13),       // slli t1, t0, 4
      r_type(0, A0, T1, 0, T1, 0x33),   // add t1, t1, a0
      i_type(8, T1, 2, T2, 0x03),       // lw t2, 8(t1)
      csrrw(0, 0x002, T2),              // csrw frm, t2
      i_type(0, T1, 2, FA0, 0x07),      // flw fa0, 0(t1)
      i_type(4, T1, 2, FA1, 0x07),      // flw fa1, 4(t1)
      fp_op(0x0c, FA0, FA0, FA1),       // fdiv.s fa0, fa0, fa1 (rd = rs1)
      fp_op(0x00, FA3, FA0, FA1),       // fadd.s fa3, fa0, fa1
      fp_op(0x08, FA4, FA3, FA3),       // fmul.s fa4, fa3, fa3
      FA1 << 27 | FA4 << 20 | FA0 << 15 | DYN << 12 | FA5 << 7 | 0x43, // fmadd.s fa5, fa0, fa4, fa1
      fp_op(0x2c, FA6, FA3, 0),                                        // fsqrt.s fa6, fa3
      r_type(0x68, 0, T0, DYN, FA7, 0x53),                             // fcvt.s.w fa7, t0
      fp_op(0x04, FA2, FA0, FA4),                                      // fsub.s fa2, fa0, fa4
      csrrs(T3, 0x001, 0),                                             // frflags t3
      i_type(5, T0, 1, T1, 0x13),                                      // slli t1, t0, 5
      OUT | T4 << 7 | 0x37,                                            // lui t4, OUT >> 12
      r_type(0, T4, T1, 0, T1, 0x33),                                  // add t1, t1, t4
      s_type(0, FA2, T1, 2, 0x27),                                     // fsw fa2, 0(t1)
      s_type(4, FA3, T1, 2, 0x27),                                     // fsw fa3, 4(t1)
      s_type(8, FA4, T1, 2, 0x27),                                     // fsw fa4, 8(t1)
      s_type(12, FA5, T1, 2, 0x27),                                    // fsw fa5, 12(t1)
      s_type(16, FA6, T1, 2, 0x27),                                    // fsw fa6, 16(t1)
      s_type(20, FA7, T1, 2, 0x27),                                    // fsw fa7, 20(t1)
      s_type(24, T3, T1, 2, 0x23),                                     // sw t3, 24(t1)
      s_type(28, FA0, T1, 2, 0x27),                                    // fsw fa0, 28(t1)
      csrrw(0, SIMT_CSR_EXIT, 0),                                      // csrw exit, zero
  };
}

constexpr uint32_t FT0 = 0, ZERO = 0, MSTATUS = 0x300;

/// FS states that differ between the lanes of a warp: FS = Initial everywhere, odd threads
/// Dirty (fmv.w.x) while the even ones wait, then every thread's flw, fsgnj.s (the warp's
/// mixed state: checked per lane, all turn Dirty) and flt.s (all Dirty: not checked); threads
/// 4k set FS back to Initial (csrc mstatus) and fle.s must make them Dirty again. Out: mstatus,
/// the two compares, at OUT + 32 t.
std::vector<uint32_t> fs_program() {
  return {
      0x00002eb7u,                          // lui t4, 0x2 (mstatus.FS = Initial)
      csrrs(0, MSTATUS, T4),                // csrs mstatus, t4
      csrrs(T0, SIMT_CSR_THREAD_ID, 0),     // t0 = thread id
      i_type(1, T0, 7, T1, 0x13),           // andi t1, t0, 1
      b_type(8, ZERO, T1, 0),               // beqz t1, +8
      r_type(0x78, 0, ZERO, 0, FT0, 0x53),  // fmv.w.x ft0, zero (odd threads)
      i_type(0, A0, 2, FA0, 0x07),          // flw fa0, 0(a0)
      r_type(0x10, FA0, FA0, 0, FA1, 0x53), // fsgnj.s fa1, fa0, fa0
      r_type(0x50, FA1, FA0, 1, T2, 0x53),  // flt.s t2, fa0, fa1
      i_type(3, T0, 7, T1, 0x13),           // andi t1, t0, 3
      b_type(12, ZERO, T1, 1),              // bnez t1, +12
      0x00004e37u,                          // lui t3, 0x4
      csrrc(0, MSTATUS, T3),                // csrc mstatus, t3 (threads 4k: FS = Initial)
      r_type(0x50, FA1, FA0, 0, T4, 0x53),  // fle.s t4, fa0, fa1
      csrrs(T3, MSTATUS, 0),                // csrr t3, mstatus
      i_type(5, T0, 1, T1, 0x13),           // slli t1, t0, 5
      OUT | T0 << 7 | 0x37,                 // lui t0, OUT >> 12
      r_type(0, T0, T1, 0, T1, 0x33),       // add t1, t1, t0
      s_type(0, T3, T1, 2, 0x23),           // sw t3, 0(t1)
      s_type(4, T2, T1, 2, 0x23),           // sw t2, 4(t1)
      s_type(8, T4, T1, 2, 0x23),           // sw t4, 8(t1)
      csrrw(0, SIMT_CSR_EXIT, 0),           // csrw exit, zero
  };
}

/// Every lane Dirty, then thread 5 turns its FPU off (csrc mstatus, FS) and every thread runs
/// fsgnj.s: thread 5's is an illegal instruction.
std::vector<uint32_t> fs_off_program() {
  return {
      0x00002eb7u,                          // lui t4, 0x2 (mstatus.FS = Initial)
      csrrs(0, MSTATUS, T4),                // csrs mstatus, t4
      r_type(0x78, 0, ZERO, 0, FT0, 0x53),  // fmv.w.x ft0, zero (every lane Dirty)
      r_type(0x10, FT0, FT0, 0, FA1, 0x53), // fsgnj.s fa1, ft0, ft0 (all Dirty)
      csrrs(T0, SIMT_CSR_THREAD_ID, 0),     // t0 = thread id
      i_type(0xffb, T0, 0, T1, 0x13),       // addi t1, t0, -5
      b_type(12, ZERO, T1, 1),              // bnez t1, +12
      0x00006e37u,                          // lui t3, 0x6
      csrrc(0, MSTATUS, T3),                // csrc mstatus, t3 (thread 5: FS = Off)
      r_type(0x10, FT0, FT0, 0, FA2, 0x53), // fsgnj.s fa2, ft0, ft0
      csrrw(0, SIMT_CSR_EXIT, 0),           // csrw exit, zero
  };
}

uint32_t bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}

/// Lane-dependent operands: exact, inexact, division by zero, 0/0, overflow, underflow, a
/// negative square root; threads 17, 21, 26 round with a non-RNE dynamic mode (their warp
/// takes the per-lane path). Threads 48..55 all run the same operations.
void thread_data(uint32_t t, uint32_t& a, uint32_t& b, uint32_t& frm) {
  frm = t == 17 ? 1 : t == 21 ? 2 : t == 26 ? 3 : 0; // warp 1: RTZ, RDN, RUP lanes
  if (t >= 48) {
    a = bits(1.5f);
    b = bits(0.5f);
    return;
  }
  switch (t % 8) {
  case 0:
    a = bits(1.0f), b = bits(1.0f);
    break;
  case 1:
    a = bits(1.0f), b = bits(3.0f);
    break;
  case 2:
    a = bits(2.0f), b = bits(0.0f);
    break;
  case 3:
    a = bits(0.0f), b = bits(0.0f);
    break;
  case 4:
    a = bits(3e38f), b = bits(1e-5f);
    break;
  case 5:
    a = bits(1e-30f), b = bits(1e12f);
    break;
  case 6:
    a = bits(-4.0f), b = bits(2.0f);
    break;
  default:
    a = bits(static_cast<float>(t) * 0.37f), b = bits(-1.25f);
    break;
  }
}

class ThreadCsrs final : public cpu::CsrExtension {
public:
  explicit ThreadCsrs(uint32_t thread) : m_thread(thread) {}
  bool read_csr(const cpu::HartState&, uint32_t csr, uint32_t& value) override {
    if (csr != SIMT_CSR_THREAD_ID && csr != SIMT_CSR_EXIT)
      return false;
    value = csr == SIMT_CSR_THREAD_ID ? m_thread : 0;
    return true;
  }
  bool write_csr(cpu::HartState&, uint32_t csr, uint32_t) override {
    exited |= csr == SIMT_CSR_EXIT;
    return csr == SIMT_CSR_EXIT;
  }
  bool exited = false;

private:
  uint32_t m_thread;
};

struct RefMem {
  SimtTestMemory& m;
  template <typename T>
  cpu::MemStatus load(uint32_t a, T& v) {
    simt::AccessError e;
    return m.access(a, &v, sizeof(T), false, e);
  }
  template <typename T>
  cpu::MemStatus store(uint32_t a, T v) {
    simt::AccessError e;
    return m.access(a, &v, sizeof(T), true, e);
  }
};

void setup(SimtTestMemory& mem, const std::vector<uint32_t>& words) {
  for (size_t i = 0; i < words.size(); ++i)
    mem.write32(CODE + 4 * static_cast<uint32_t>(i), words[i]);
  for (uint32_t t = 0; t < THREADS; ++t) {
    uint32_t a, b, frm;
    thread_data(t, a, b, frm);
    mem.write32(DATA + 16 * t, a);
    mem.write32(DATA + 16 * t + 4, b);
    mem.write32(DATA + 16 * t + 8, frm);
  }
}

/// Runs thread `t` alone on the scalar ISA model; false on a trap or a runaway.
bool run_scalar(SimtTestMemory& mem, uint32_t t) {
  ThreadCsrs csrs(t);
  cpu::HartState s;
  s.reset(CODE, t);
  s.csr_ext = &csrs;
  s.x[A0] = DATA;
  RefMem m{mem};
  for (int n = 0; n < 1000 && !csrs.exited; ++n) {
    const cpu::Decoded d = cpu::decode(mem.read32(s.pc));
    const cpu::ExecResult r = cpu::exec(d, s, m);
    if (r.event == cpu::Event::TRAP)
      return false;
    s.pc = r.next_pc;
  }
  return csrs.exited;
}

simt::SimtParams params(simt::Reconvergence policy, bool timed) {
  simt::SimtParams p = small_params(policy);
  p.stack_bytes = 1024;
  p.timed = timed;
  return p;
}

SimtTestMemory memory(const simt::SimtParams& p, const std::vector<uint32_t>& words) {
  SimtTestMemory m(1u << 20, p.thread_slots() * p.stack_bytes);
  setup(m, words);
  return m;
}

/// `words` run by THREADS threads on a cluster (memory `mem`) under `policy`; `ref` is the same
/// memory for run_scalar().
struct Launch {
  simt::SimtParams p;
  SimtTestMemory mem;
  SimtTestMemory ref;
  simt::SimtCluster cluster;
  Launch(simt::Reconvergence policy, bool timed, const std::vector<uint32_t>& words)
      : p(params(policy, timed)), mem(memory(p, words)), ref(memory(p, words)),
        cluster(p, mem, nullptr) {
    cluster.launch(CODE, DATA, THREADS);
    cluster.run_to_completion();
  }
  std::string fault() const { return cluster.fault() ? cluster.fault()->report.to_string() : ""; }
};

void expect_lanes_match_scalar(simt::Reconvergence policy, bool timed) {
  Launch l(policy, timed, program());
  ASSERT_EQ(l.cluster.state(), simt::SimtCluster::State::DONE) << l.fault();
  uint32_t flags_seen = 0;
  for (uint32_t t = 0; t < THREADS; ++t) {
    ASSERT_TRUE(run_scalar(l.ref, t)) << "thread " << t;
    for (uint32_t w = 0; w < OUT_WORDS; ++w)
      EXPECT_EQ(l.mem.read32(OUT + 32 * t + 4 * w), l.ref.read32(OUT + 32 * t + 4 * w))
          << "thread " << t << " word " << w << (w == 6 ? " (fflags)" : "");
    flags_seen |= 1u << (l.ref.read32(OUT + 32 * t + 24) & 0x1f);
  }
  // The operands cover several distinct flag combinations, the empty one included.
  EXPECT_TRUE(flags_seen & 1u);
  EXPECT_GE(__builtin_popcount(flags_seen), 5);
}

void expect_fs_matches_scalar(simt::Reconvergence policy, bool timed) {
  Launch l(policy, timed, fs_program());
  ASSERT_EQ(l.cluster.state(), simt::SimtCluster::State::DONE) << l.fault();
  for (uint32_t t = 0; t < THREADS; ++t) {
    ASSERT_TRUE(run_scalar(l.ref, t)) << "thread " << t;
    for (uint32_t w = 0; w < 3; ++w)
      EXPECT_EQ(l.mem.read32(OUT + 32 * t + 4 * w), l.ref.read32(OUT + 32 * t + 4 * w))
          << "thread " << t << " word " << w;
    EXPECT_EQ(l.mem.read32(OUT + 32 * t) & cpu::mstatus::FS, cpu::mstatus::FS_DIRTY)
        << "thread " << t;
  }
}

void expect_fs_off_faults(simt::Reconvergence policy, bool timed) {
  Launch l(policy, timed, fs_off_program());
  ASSERT_EQ(l.cluster.state(), simt::SimtCluster::State::FAULT);
  const simt::SimtCluster::Fault& f = *l.cluster.fault();
  EXPECT_EQ(f.lane, 5u) << f.report.to_string(); // thread 5: lane 5 of the first warp
  EXPECT_EQ(f.pc, CODE + 4 * 9) << f.report.to_string();
  EXPECT_EQ(f.report.kind, "illegal instruction") << f.report.to_string();
}

TEST(SimtFpFlags, FsStateMatchesTheScalarModelIpdom) {
  expect_fs_matches_scalar(simt::Reconvergence::IPDOM, false);
}
TEST(SimtFpFlags, FsStateMatchesTheScalarModelMinSpPcTimed) {
  expect_fs_matches_scalar(simt::Reconvergence::MINSP_PC, true);
}
TEST(SimtFpFlags, ALaneThatTurnsItsFpuOffFaultsOnTheNextFInstructionIpdom) {
  expect_fs_off_faults(simt::Reconvergence::IPDOM, false);
}
TEST(SimtFpFlags, ALaneThatTurnsItsFpuOffFaultsOnTheNextFInstructionMinSpPcTimed) {
  expect_fs_off_faults(simt::Reconvergence::MINSP_PC, true);
}

TEST(SimtFpFlags, LaneFlagsMatchTheScalarModelIpdom) {
  expect_lanes_match_scalar(simt::Reconvergence::IPDOM, false);
}
TEST(SimtFpFlags, LaneFlagsMatchTheScalarModelMinSpPcTimed) {
  expect_lanes_match_scalar(simt::Reconvergence::MINSP_PC, true);
}

} // namespace
