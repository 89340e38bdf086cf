// GrUG instruction decode against words produced by the RISC-V assembler from the
// firmware's .insn wrappers (riscv64-unknown-elf-gcc -march=rv32imf, objdump).

#include "models/grug_core/grug_isa.h"

#include <gtest/gtest.h>

#include <cstring>

namespace {

using grug::InsnKind;

// grug_set_origin(fa0, fa1, fa2); grug_set_direction(fa3, fa4, fa5); a0 = grug_trav(fa6)
constexpr uint32_t ASM_SETO = 0x60b5100bu;
constexpr uint32_t ASM_SETD = 0x7ae6900bu;
constexpr uint32_t ASM_TRAV = 0x0008050bu;

TEST(GrugIsa, DecodesAssemblerOutput) {
  const grug::DecodedInsn o = grug::decode_insn(ASM_SETO);
  EXPECT_EQ(o.kind, InsnKind::SET_ORIGIN);
  EXPECT_EQ(o.rs1, 10);
  EXPECT_EQ(o.rs2, 11);
  EXPECT_EQ(o.rs3, 12);
  const grug::DecodedInsn d = grug::decode_insn(ASM_SETD);
  EXPECT_EQ(d.kind, InsnKind::SET_DIRECTION);
  EXPECT_EQ(d.rs1, 13);
  EXPECT_EQ(d.rs2, 14);
  EXPECT_EQ(d.rs3, 15);
  const grug::DecodedInsn t = grug::decode_insn(ASM_TRAV);
  EXPECT_EQ(t.kind, InsnKind::TRAV);
  EXPECT_EQ(t.rd, 10);
  EXPECT_EQ(t.rs1, 16);
  EXPECT_EQ(grug::disassemble_insn(ASM_TRAV), "grug.trav x10, f16");
  EXPECT_EQ(grug::disassemble_insn(ASM_SETO), "grug.seto f10, f11, f12");
  EXPECT_EQ(grug::disassemble_insn(ASM_SETD), "grug.setd f13, f14, f15");
}

TEST(GrugIsa, ReservedEncodingsAreIllegal) {
  const uint32_t reserved[] = {
      ASM_TRAV | (1u << 20), // rs2 != 0
      ASM_TRAV | (1u << 25), // funct7 != 0
      ASM_TRAV | (2u << 12), // funct3 2
      0x0000700Bu,           // funct3 7
      ASM_SETO | (1u << 7),  // rd != 0
      ASM_SETO | (2u << 25), // funct2 2
      ASM_SETO | (3u << 25), // funct2 3
      ASM_TRAV & ~0x7Fu,     // not custom-0
      ASM_TRAV ^ 0x20u,      // custom-1 (0x2B)
  };
  for (uint32_t word : reserved)
    EXPECT_EQ(grug::decode_insn(word).kind, InsnKind::ILLEGAL) << std::hex << word;
}

TEST(GrugIsa, MatchMaskPairsDoNotOverlap) {
  const uint32_t match[] = {GRUG_INSN_TRAV_MATCH, GRUG_INSN_SETO_MATCH, GRUG_INSN_SETD_MATCH};
  const uint32_t mask[] = {GRUG_INSN_TRAV_MASK, GRUG_INSN_SETO_MASK, GRUG_INSN_SETD_MASK};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(match[i] & ~mask[i], 0u) << i;
    EXPECT_EQ(match[i] & 0x7Fu, GRUG_INSN_OPCODE) << i;
    for (int j = i + 1; j < 3; ++j)
      EXPECT_NE((match[i] ^ match[j]) & mask[i] & mask[j], 0u) << i << " overlaps " << j;
  }
}

TEST(GrugIsa, SetRayCopiesFloatRegisters) {
  uint32_t f[32] = {};
  const float values[6] = {0.5f, -0.25f, 1.0f, 0.0f, -1.0f, 0.125f};
  for (int i = 0; i < 6; ++i)
    std::memcpy(&f[10 + i], &values[i], 4);
  grug::RayRegisters ray{};
  EXPECT_TRUE(grug::execute_set_ray(grug::decode_insn(ASM_SETO), f, ray));
  EXPECT_TRUE(grug::execute_set_ray(grug::decode_insn(ASM_SETD), f, ray));
  EXPECT_FALSE(grug::execute_set_ray(grug::decode_insn(ASM_TRAV), f, ray));
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(ray.origin[a], values[a]);
    EXPECT_EQ(ray.direction[a], values[3 + a]);
  }
}

} // namespace
