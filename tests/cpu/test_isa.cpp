/// Decode table: no overlapping encodings, field extraction, disassembly text.

#include "models/cpu/isa.h"

#include <gtest/gtest.h>

#include <string>

namespace {

using cpu::decode;
using cpu::disassemble;
using cpu::Op;

TEST(DecodeTable, NoTwoRowsMatchTheSameWord) {
  const cpu::InsnInfo* t = cpu::insn_table();
  const size_t n = cpu::insn_table_size();
  ASSERT_GT(n, 80u);
  for (size_t i = 0; i < n; ++i) {
    EXPECT_EQ(t[i].match & ~t[i].mask, 0u) << t[i].name << ": match has bits outside mask";
    for (size_t j = i + 1; j < n; ++j) {
      const uint32_t common = t[i].mask & t[j].mask;
      EXPECT_NE((t[i].match ^ t[j].match) & common, 0u)
          << t[i].name << " and " << t[j].name << " overlap";
    }
  }
}

TEST(DecodeTable, EveryRowDecodesToItself) {
  const cpu::InsnInfo* t = cpu::insn_table();
  for (size_t i = 0; i < cpu::insn_table_size(); ++i) {
    // The match value with rounding mode and register fields as encoded.
    EXPECT_EQ(decode(t[i].match).op, t[i].op) << t[i].name;
    EXPECT_EQ(cpu::insn_info(t[i].op).name, std::string(t[i].name));
  }
}

TEST(Decode, ImmediatesAndRegisters) {
  // addi a0, a1, -1
  cpu::Decoded d = decode(0xfff58513u);
  EXPECT_EQ(d.op, Op::ADDI);
  EXPECT_EQ(d.rd, 10);
  EXPECT_EQ(d.rs1, 11);
  EXPECT_EQ(d.imm, -1);
  // sw a0, -4(sp)
  d = decode(0xfea12e23u);
  EXPECT_EQ(d.op, Op::SW);
  EXPECT_EQ(d.imm, -4);
  EXPECT_EQ(d.rs2, 10);
  // beq zero, zero, -8  (0xfe000ce3)
  d = decode(0xfe000ce3u);
  EXPECT_EQ(d.op, Op::BEQ);
  EXPECT_EQ(d.imm, -8);
  // jal ra, +2048 (0x001000ef encodes imm[11]=1)
  d = decode(0x001000efu);
  EXPECT_EQ(d.op, Op::JAL);
  EXPECT_EQ(d.imm, 2048);
  // lui a0, 0x80000
  d = decode(0x80000537u);
  EXPECT_EQ(d.imm, static_cast<int32_t>(0x80000000u));
  // An x0 destination goes to the sink register.
  EXPECT_EQ(decode(0x00500013u).rd, cpu::X_SINK); // addi zero, zero, 5
  // Compressed and unknown words are illegal.
  EXPECT_EQ(decode(0x00000000u).op, Op::ILLEGAL);
  EXPECT_EQ(decode(0xffffffffu).op, Op::ILLEGAL);
  EXPECT_EQ(decode(0x4501u).op, Op::ILLEGAL); // c.li a0, 0
}

TEST(Disassemble, Samples) {
  EXPECT_EQ(disassemble(0x00150513u, 0), "addi a0, a0, 1");
  EXPECT_EQ(disassemble(0xfea12e23u, 0), "sw a0, -4(sp)");
  EXPECT_EQ(disassemble(0x0007a503u, 0), "lw a0, 0(a5)");
  EXPECT_EQ(disassemble(0xfe000ce3u, 0x80000010u), "beq zero, zero, 0x80000008");
  EXPECT_EQ(disassemble(0x80000537u, 0), "lui a0, 0x80000");
  EXPECT_EQ(disassemble(0x02b50533u, 0), "mul a0, a0, a1");
  EXPECT_EQ(disassemble(0xf1401073u, 0), "csrrw zero, mhartid, zero");
  EXPECT_EQ(disassemble(0x30200073u, 0), "mret");
  EXPECT_EQ(disassemble(0x00b57553u, 0), "fadd.s fa0, fa0, fa1"); // dyn rm
  EXPECT_EQ(disassemble(0x00b51553u, 0), "fadd.s fa0, fa0, fa1, rtz");
  EXPECT_EQ(disassemble(0x60b57543u, 0), "fmadd.s fa0, fa0, fa1, fa2");
  EXPECT_EQ(disassemble(0xc0051553u, 0), "fcvt.w.s a0, fa0, rtz");
  EXPECT_EQ(disassemble(0x0ff0000fu, 0), "fence iorw,iorw");
  EXPECT_EQ(disassemble(0x00000000u, 0), "unknown 0x00000000");
  EXPECT_EQ(disassemble(0x40a5d593u, 0), "srai a1, a1, 10");
}

TEST(Names, CsrsAndTimingClasses) {
  EXPECT_STREQ(cpu::csr_name(0x300), "mstatus");
  EXPECT_STREQ(cpu::csr_name(0xc02), "instret");
  EXPECT_EQ(cpu::csr_name(0x7ff), nullptr);
  EXPECT_STREQ(cpu::timing_class_name(cpu::insn_info(Op::FDIV_S).timing), "fdiv");
  EXPECT_STREQ(cpu::timing_class_name(cpu::insn_info(Op::LW).timing), "load");
}

} // namespace
