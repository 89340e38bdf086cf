#include "models/grug_core/grug_isa.h"

#include <cstdio>
#include <cstring>

namespace grug {

bool execute_set_ray(const DecodedInsn& insn, const uint32_t f[32], RayRegisters& ray) {
  float* target = nullptr;
  if (insn.kind == InsnKind::SET_ORIGIN)
    target = ray.origin;
  else if (insn.kind == InsnKind::SET_DIRECTION)
    target = ray.direction;
  else
    return false;
  const uint8_t sources[3] = {insn.rs1, insn.rs2, insn.rs3};
  for (int a = 0; a < 3; ++a)
    std::memcpy(&target[a], &f[sources[a]], sizeof(float));
  return true;
}

const char* insn_name(InsnKind kind) {
  switch (kind) {
  case InsnKind::TRAV:
    return "grug.trav";
  case InsnKind::SET_ORIGIN:
    return "grug.seto";
  case InsnKind::SET_DIRECTION:
    return "grug.setd";
  case InsnKind::ILLEGAL:
    break;
  }
  return "grug.illegal";
}

std::string disassemble_insn(uint32_t insn) {
  const DecodedInsn d = decode_insn(insn);
  char text[64];
  switch (d.kind) {
  case InsnKind::TRAV:
    std::snprintf(text, sizeof text, "grug.trav x%u, f%u", unsigned{d.rd}, unsigned{d.rs1});
    break;
  case InsnKind::SET_ORIGIN:
  case InsnKind::SET_DIRECTION:
    std::snprintf(text, sizeof text, "%s f%u, f%u, f%u", insn_name(d.kind), unsigned{d.rs1},
                  unsigned{d.rs2}, unsigned{d.rs3});
    break;
  case InsnKind::ILLEGAL:
    std::snprintf(text, sizeof text, "grug.illegal 0x%08x", insn);
    break;
  }
  return text;
}

} // namespace grug
