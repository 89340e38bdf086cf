#pragma once

// Decode and architectural semantics of the GrUG custom-0 instructions for the cores that
// issue them (host hart or SIMT lane). The encodings come from firmware/include/grug_insn.h,
// the single source the firmware's .insn wrappers use too. The core's own decoder routes every
// custom-0 word here (cpu::Event::ACCEL); grug.seto/grug.setd write the issuing hart's
// RayRegisters, grug.trav is sent to the GrUG unit with them.

#include "firmware/include/grug_insn.h"

#include <cstdint>
#include <string>

namespace grug {

enum class InsnKind : uint8_t { TRAV, SET_ORIGIN, SET_DIRECTION, ILLEGAL };

/// Register fields of a GrUG instruction: rd is an x register, rs1..rs3 f registers.
struct DecodedInsn {
  InsnKind kind;
  uint8_t rd;
  uint8_t rs1;
  uint8_t rs2;
  uint8_t rs3;
};

/// Per-hart architectural ray state written by grug.seto / grug.setd (reset: all zero).
struct RayRegisters {
  float origin[3];
  float direction[3];
};

/// Decodes a 32-bit word; ILLEGAL for custom-0 words that match no GrUG instruction (the core
/// raises an illegal-instruction exception) and for words outside custom-0.
constexpr DecodedInsn decode_insn(uint32_t insn) {
  const auto field = [insn](unsigned lsb, unsigned width) {
    return static_cast<uint8_t>((insn >> lsb) & ((1u << width) - 1u));
  };
  InsnKind kind = InsnKind::ILLEGAL;
  if ((insn & GRUG_INSN_TRAV_MASK) == GRUG_INSN_TRAV_MATCH)
    kind = InsnKind::TRAV;
  else if ((insn & GRUG_INSN_SETO_MASK) == GRUG_INSN_SETO_MATCH)
    kind = InsnKind::SET_ORIGIN;
  else if ((insn & GRUG_INSN_SETD_MASK) == GRUG_INSN_SETD_MATCH)
    kind = InsnKind::SET_DIRECTION;
  return DecodedInsn{kind, field(7, 5), field(15, 5), field(20, 5), field(27, 5)};
}

/// Executes grug.seto / grug.setd: copies f[rs1], f[rs2], f[rs3] (single-precision bit
/// patterns) into the ray registers. Returns false for any other kind.
bool execute_set_ray(const DecodedInsn& insn, const uint32_t f[32], RayRegisters& ray);

const char* insn_name(InsnKind kind);
/// "grug.trav x10, f16", "grug.seto f10, f11, f12", or "grug.illegal 0x...".
std::string disassemble_insn(uint32_t insn);

} // namespace grug
