#include "models/cpu/isa.h"

#include "models/cpu/csr_numbers.h"

#include <fmt/format.h>

#include <array>

namespace cpu {

namespace {

constexpr InsnInfo TABLE[] = {
#define INSN(id, name, match, mask, fmt, timing, operands)                                         \
  {Op::id, name, match, mask, Format::fmt, TimingClass::timing, operands},
#include "models/cpu/insn_table.inc"
#undef INSN
    {Op::ILLEGAL, "unknown", 0, 0, Format::R, TimingClass::SYSTEM, "i"},
};
static_assert(sizeof(TABLE) / sizeof(TABLE[0]) == static_cast<size_t>(Op::COUNT));

constexpr const char* X_NAMES[] = {"zero", "ra", "sp",  "gp",  "tp", "t0", "t1", "t2",
                                   "s0",   "s1", "a0",  "a1",  "a2", "a3", "a4", "a5",
                                   "a6",   "a7", "s2",  "s3",  "s4", "s5", "s6", "s7",
                                   "s8",   "s9", "s10", "s11", "t3", "t4", "t5", "t6"};
constexpr const char* F_NAMES[] = {"ft0", "ft1", "ft2",  "ft3",  "ft4", "ft5", "ft6",  "ft7",
                                   "fs0", "fs1", "fa0",  "fa1",  "fa2", "fa3", "fa4",  "fa5",
                                   "fa6", "fa7", "fs2",  "fs3",  "fs4", "fs5", "fs6",  "fs7",
                                   "fs8", "fs9", "fs10", "fs11", "ft8", "ft9", "ft10", "ft11"};
constexpr const char* RM_NAMES[] = {"rne", "rtz", "rdn", "rup", "rmm", "rm5", "rm6", "dyn"};

int32_t imm_i(uint32_t w) {
  return static_cast<int32_t>(w) >> 20;
}
int32_t imm_s(uint32_t w) {
  return (static_cast<int32_t>(w & 0xfe000000u) >> 20) | static_cast<int32_t>((w >> 7) & 0x1f);
}
int32_t imm_b(uint32_t w) {
  return (static_cast<int32_t>(w & 0x80000000u) >> 19) | static_cast<int32_t>((w & 0x80) << 4) |
         static_cast<int32_t>((w >> 20) & 0x7e0) | static_cast<int32_t>((w >> 7) & 0x1e);
}
int32_t imm_u(uint32_t w) {
  return static_cast<int32_t>(w & 0xfffff000u);
}
int32_t imm_j(uint32_t w) {
  return (static_cast<int32_t>(w & 0x80000000u) >> 11) | static_cast<int32_t>(w & 0xff000) |
         static_cast<int32_t>((w >> 9) & 0x800) | static_cast<int32_t>((w >> 20) & 0x7fe);
}

/// Destination written to the integer file (x0 goes to the sink).
bool writes_x(const InsnInfo& info) {
  const char* t = info.operands;
  return t[0] == 'D';
}

} // namespace

const InsnInfo* insn_table() {
  return TABLE;
}
size_t insn_table_size() {
  return static_cast<size_t>(Op::ILLEGAL);
}
const InsnInfo& insn_info(Op op) {
  return TABLE[static_cast<size_t>(op)];
}

const char* timing_class_name(TimingClass t) {
  static constexpr const char* NAMES[] = {"alu",  "mul",   "div",    "load", "store",  "branch",
                                          "jump", "fpu",   "fma",    "fdiv", "fsqrt",  "fcvt",
                                          "fcmp", "fload", "fstore", "csr",  "system", "custom"};
  static_assert(sizeof(NAMES) / sizeof(NAMES[0]) == static_cast<size_t>(TimingClass::COUNT));
  return NAMES[static_cast<size_t>(t)];
}

Decoded decode(uint32_t w) {
  Decoded d;
  d.raw = w;
  d.op = Op::ILLEGAL;
  const InsnInfo* info = nullptr;
  for (size_t i = 0; i < insn_table_size(); ++i)
    if ((w & TABLE[i].mask) == TABLE[i].match) {
      info = &TABLE[i];
      break;
    }
  if (!info)
    return d;
  d.op = info->op;
  d.rd = static_cast<uint8_t>((w >> 7) & 0x1f);
  d.rs1 = static_cast<uint8_t>((w >> 15) & 0x1f);
  d.rs2 = static_cast<uint8_t>((w >> 20) & 0x1f);
  d.rs3 = static_cast<uint8_t>(w >> 27);
  d.rm = static_cast<uint8_t>((w >> 12) & 7);
  switch (info->format) {
  case Format::R:
  case Format::R4:
    d.imm = 0;
    break;
  case Format::I:
    d.imm = imm_i(w);
    break;
  case Format::S:
    d.imm = imm_s(w);
    break;
  case Format::B:
    d.imm = imm_b(w);
    break;
  case Format::U:
    d.imm = imm_u(w);
    break;
  case Format::J:
    d.imm = imm_j(w);
    break;
  }
  if (info->timing == TimingClass::CSR)
    d.imm = static_cast<int32_t>(w >> 20);
  if (d.rd == 0 && writes_x(*info))
    d.rd = X_SINK;
  if (info->timing == TimingClass::LOAD || info->timing == TimingClass::FLOAD)
    d.flags = DECODED_LOAD;
  else if (info->timing == TimingClass::STORE || info->timing == TimingClass::FSTORE)
    d.flags = DECODED_STORE;
  return d;
}

const char* x_reg_name(unsigned r) {
  return r < 32 ? X_NAMES[r] : "zero";
}
const char* f_reg_name(unsigned r) {
  return F_NAMES[r & 31];
}

std::string disassemble(const Decoded& d, uint32_t pc) {
  const InsnInfo& info = insn_info(d.op);
  if (d.op == Op::ILLEGAL)
    return fmt::format("unknown 0x{:08x}", d.raw);
  std::string s = info.name;
  if (*info.operands)
    s += ' ';
  const unsigned rd = d.rd == X_SINK ? 0 : d.rd;
  for (const char* t = info.operands; *t; ++t) {
    switch (*t) {
    case 'D':
      s += x_reg_name(rd);
      break;
    case 'S':
      s += x_reg_name(d.rs1);
      break;
    case 'T':
      s += x_reg_name(d.rs2);
      break;
    case 'd':
      s += f_reg_name(rd);
      break;
    case 's':
      s += f_reg_name(d.rs1);
      break;
    case 't':
      s += f_reg_name(d.rs2);
      break;
    case 'r':
      s += f_reg_name(d.rs3);
      break;
    case 'i':
      s += fmt::format("{}", d.imm);
      break;
    case 'h':
      s += fmt::format("{}", d.rs2);
      break;
    case 'o':
    case 'p':
      s += fmt::format("{}({})", d.imm, x_reg_name(d.rs1));
      break;
    case 'b':
      s += fmt::format("0x{:x}", pc + static_cast<uint32_t>(d.imm));
      break;
    case 'u':
      s += fmt::format("0x{:x}", static_cast<uint32_t>(d.imm) >> 12);
      break;
    case 'z':
      s += fmt::format("{}", d.rs1);
      break;
    case 'c': {
      const uint32_t csr = static_cast<uint32_t>(d.imm) & 0xfff;
      const char* name = csr_name(csr);
      s += name ? std::string(name) : fmt::format("0x{:03x}", csr);
      break;
    }
    case 'm':
      if (d.rm != 7)
        s += fmt::format(", {}", RM_NAMES[d.rm]);
      break;
    case 'f': {
      const auto set = [](uint32_t bits) {
        std::string r;
        for (int b = 3; b >= 0; --b)
          if (bits & (1u << b))
            r += "iorw"[3 - b];
        return r.empty() ? std::string("0") : r;
      };
      s += set((d.raw >> 24) & 0xf) + "," + set((d.raw >> 20) & 0xf);
      break;
    }
    default:
      s += *t;
      break;
    }
  }
  return s;
}

std::string disassemble(uint32_t insn, uint32_t pc) {
  return disassemble(decode(insn), pc);
}

std::string trace_line(uint64_t n, const Decoded& d, uint32_t pc, const uint32_t* x_after,
                       const uint32_t* f_after, uint32_t addr, uint32_t stored) {
  std::string s = fmt::format("{:>8} 0x{:08x} (0x{:08x}) {}", n, pc, d.raw, disassemble(d, pc));
  const InsnInfo& info = insn_info(d.op);
  for (const char* t = info.operands; *t; ++t) {
    if (*t == 'D' && d.rd != X_SINK)
      s += fmt::format("  {} <- 0x{:08x}", x_reg_name(d.rd), x_after[d.rd]);
    else if (*t == 'd')
      s += fmt::format("  {} <- 0x{:08x}", f_reg_name(d.rd), f_after[d.rd]);
  }
  if (d.flags & DECODED_LOAD)
    s += fmt::format("  mem 0x{:08x}", addr);
  if (d.flags & DECODED_STORE) {
    const unsigned digits = d.op == Op::SB ? 2 : d.op == Op::SH ? 4 : 8;
    s += fmt::format("  mem 0x{:08x} <- 0x{:0{}x}", addr,
                     digits == 8 ? stored : stored & ((1u << (4 * digits)) - 1), digits);
  }
  return s;
}

const char* csr_name(uint32_t csr) {
  switch (csr) {
#define CSR_NAME(id, num, name)                                                                    \
  case num:                                                                                        \
    return name;
    GRUG_CPU_CSRS(CSR_NAME)
#undef CSR_NAME
  default:
    return nullptr;
  }
}

} // namespace cpu
