#pragma once
/// An x86-64 machine-code encoder of the few instruction forms translated runs need
/// (RunTranslator): general registers, SSE scalar single, one VEX FMA form, forward and backward
/// jumps. It knows nothing of the guest ISA.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <vector>

namespace simt::x86 {

/// x86-64 general registers (low 3 bits and REX bit).
enum Reg : uint8_t { RAX, RCX, RDX, RBX, RSP, RBP, RSI, RDI, R8, R9, R10, R11, R12, R13, R14, R15 };
/// Condition codes (Jcc / SETcc low nibble).
enum Cond : uint8_t { B = 2, AE = 3, E = 4, NE = 5, BE = 6, A = 7, P = 0xa, L = 0xc };

/// A memory operand [base + index * scale + disp].
struct Mem {
  Reg base;
  int32_t disp = 0;
  int index = -1;
  unsigned scale = 1;
};

/// Appends encoded instructions to `code`; jumps are patched in place by bind().
class Encoder {
public:
  std::vector<uint8_t> code;

  void byte(unsigned b) { code.push_back(static_cast<uint8_t>(b)); }
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i)
      byte(v >> (8 * i));
  }
  size_t here() const { return code.size(); }

  /// REX prefix for a reg field `r` and a memory operand (or an r/m register `m`).
  void rex(bool w, unsigned r, const Mem& m) {
    const unsigned x = m.index >= 0 ? static_cast<unsigned>(m.index) : 0;
    const unsigned v = 0x40 | (w ? 8 : 0) | ((r >> 3) << 2) | ((x >> 3) << 1) | (m.base >> 3);
    if (v != 0x40)
      byte(v);
  }
  void rex_rr(bool w, unsigned r, unsigned m) {
    const unsigned v = 0x40 | (w ? 8 : 0) | ((r >> 3) << 2) | (m >> 3);
    if (v != 0x40)
      byte(v);
  }
  /// ModRM (+ SIB, displacement) of reg field `r` and memory operand `m`.
  void modrm(unsigned r, const Mem& m) {
    const unsigned base = m.base & 7;
    const bool sib = m.index >= 0 || base == 4;
    unsigned mod = 2;
    if (m.disp == 0 && base != 5)
      mod = 0;
    else if (m.disp >= -128 && m.disp <= 127)
      mod = 1;
    byte((mod << 6) | ((r & 7) << 3) | (sib ? 4 : base));
    if (sib) {
      const unsigned ss = m.scale == 8 ? 3 : m.scale == 4 ? 2 : m.scale == 2 ? 1 : 0;
      const unsigned idx = m.index >= 0 ? (static_cast<unsigned>(m.index) & 7) : 4;
      byte((ss << 6) | (idx << 3) | base);
    }
    if (mod == 1)
      byte(static_cast<uint8_t>(m.disp));
    else if (mod == 2)
      u32(static_cast<uint32_t>(m.disp));
  }
  /// [prefix] [REX] opcode bytes, ModRM for (r, m).
  void op_mem(unsigned prefix, bool w, std::initializer_list<uint8_t> op, unsigned r,
              const Mem& m) {
    if (prefix)
      byte(prefix);
    rex(w, r, m);
    for (uint8_t b : op)
      byte(b);
    modrm(r, m);
  }
  void op_rr(unsigned prefix, bool w, std::initializer_list<uint8_t> op, unsigned r, unsigned m) {
    if (prefix)
      byte(prefix);
    rex_rr(w, r, m);
    for (uint8_t b : op)
      byte(b);
    byte(0xc0 | ((r & 7) << 3) | (m & 7));
  }

  void load32(Reg r, const Mem& m) { op_mem(0, false, {0x8b}, r, m); }
  void load64(Reg r, const Mem& m) { op_mem(0, true, {0x8b}, r, m); }
  void store32(const Mem& m, Reg r) { op_mem(0, false, {0x89}, r, m); }
  void store64(const Mem& m, Reg r) { op_mem(0, true, {0x89}, r, m); }
  void store_imm32(const Mem& m, uint32_t v) {
    op_mem(0, false, {0xc7}, 0, m);
    u32(v);
  }
  void mov_rr32(Reg dst, Reg src) { op_rr(0, false, {0x89}, src, dst); }
  void mov_imm32(Reg r, uint32_t v) {
    if (r >= 8)
      byte(0x41);
    byte(0xb8 + (r & 7));
    u32(v);
  }
  /// add/or/and/sub/xor/cmp r32, m32 (`opc` 0x03 0x0b 0x23 0x2b 0x33 0x3b).
  void alu_mem(uint8_t opc, Reg r, const Mem& m) { op_mem(0, false, {opc}, r, m); }
  /// add/or/and/sub/xor/cmp dst, src (register forms 0x01 0x09 0x21 0x29 0x31 0x39).
  void alu_rr(uint8_t opc, Reg dst, Reg src, bool w = false) { op_rr(0, w, {opc}, src, dst); }
  /// /n of 0x81 (add 0, or 1, and 4, sub 5, xor 6, cmp 7) with an immediate.
  void alu_imm(unsigned n, Reg r, uint32_t imm, bool w = false) {
    const auto s = static_cast<int32_t>(imm);
    if (s >= -128 && s <= 127) {
      op_rr(0, w, {0x83}, n, r);
      byte(imm);
    } else {
      op_rr(0, w, {0x81}, n, r);
      u32(imm);
    }
  }
  /// shl 4, shr 5, sar 7 by an immediate / by cl.
  void shift_imm(unsigned n, Reg r, unsigned count, bool w = false) {
    op_rr(0, w, {0xc1}, n, r);
    byte(count);
  }
  void shift_cl(unsigned n, Reg r) { op_rr(0, false, {0xd3}, n, r); }
  void imul_mem(Reg r, const Mem& m) { op_mem(0, false, {0x0f, 0xaf}, r, m); }
  void imul_rr(Reg dst, Reg src) { op_rr(0, false, {0x0f, 0xaf}, dst, src); }
  void imul_imm(Reg dst, Reg src, uint32_t imm) {
    op_rr(0, false, {0x69}, dst, src);
    u32(imm);
  }
  void imul_rr64(Reg dst, Reg src) { op_rr(0, true, {0x0f, 0xaf}, dst, src); }
  void movsxd(Reg r, const Mem& m) { op_mem(0, true, {0x63}, r, m); }
  void movsxd_rr(Reg dst, Reg src) { op_rr(0, true, {0x63}, dst, src); }
  void movzx8(Reg r, const Mem& m) { op_mem(0, false, {0x0f, 0xb6}, r, m); }
  void movsx8(Reg r, const Mem& m) { op_mem(0, false, {0x0f, 0xbe}, r, m); }
  void movzx16(Reg r, const Mem& m) { op_mem(0, false, {0x0f, 0xb7}, r, m); }
  void movsx16(Reg r, const Mem& m) { op_mem(0, false, {0x0f, 0xbf}, r, m); }
  void lea(Reg r, const Mem& m, bool w = false) { op_mem(0, w, {0x8d}, r, m); }
  /// setcc on the low byte of eax/ecx/edx/ebx (no REX needed).
  void setcc(Cond c, Reg r) { op_rr(0, false, {0x0f, static_cast<uint8_t>(0x90 + c)}, 0, r); }
  void test_imm(Reg r, uint32_t imm) {
    op_rr(0, false, {0xf7}, 0, r);
    u32(imm);
  }
  void test_rr(Reg a, Reg b, bool w = false) { op_rr(0, w, {0x85}, b, a); }
  void div(Reg r, bool is_signed) { op_rr(0, false, {0xf7}, is_signed ? 7 : 6, r); }
  void cdq() { byte(0x99); }
  void inc(Reg r) { op_rr(0, false, {0xff}, 0, r); }
  void push(Reg r) {
    if (r >= 8)
      byte(0x41);
    byte(0x50 + (r & 7));
  }
  void pop(Reg r) {
    if (r >= 8)
      byte(0x41);
    byte(0x58 + (r & 7));
  }
  void ret() { byte(0xc3); }

  // SSE (xmm0..xmm15: REX as for the general registers).
  void movd_load(unsigned x, const Mem& m) { op_mem(0x66, false, {0x0f, 0x6e}, x, m); }
  void movd_store(const Mem& m, unsigned x) { op_mem(0x66, false, {0x0f, 0x7e}, x, m); }
  /// addss 0x58, mulss 0x59, subss 0x5c, divss 0x5e, sqrtss 0x51: xmm `x` op= m32.
  void ss_mem(uint8_t opc, unsigned x, const Mem& m) { op_mem(0xf3, false, {0x0f, opc}, x, m); }
  void ucomiss_mem(unsigned x, const Mem& m) { op_mem(0, false, {0x0f, 0x2e}, x, m); }
  void ucomiss_rr(unsigned a, unsigned b) { op_rr(0, false, {0x0f, 0x2e}, a, b); }
  void cvtsi2ss_mem(unsigned x, const Mem& m) { op_mem(0xf3, false, {0x0f, 0x2a}, x, m); }
  void cvtsi2ss_r64(unsigned x, Reg r) { op_rr(0xf3, true, {0x0f, 0x2a}, x, r); }
  void xorps(unsigned a, unsigned b) { op_rr(0, false, {0x0f, 0x57}, a, b); }
  /// vfm*213ss x, v, r/m (VEX.LIG.66.0F38.W0 `opc`): x = +-(x * v) +- r/m.
  void vex_fma213(uint8_t opc, unsigned x, unsigned v, const Mem* m, unsigned rm_reg) {
    const unsigned b = m ? static_cast<unsigned>(m->base) : rm_reg;
    const unsigned xi = m && m->index >= 0 ? static_cast<unsigned>(m->index) : 0;
    byte(0xc4);
    byte(((~x >> 3) & 1) << 7 | ((~xi >> 3) & 1) << 6 | ((~b >> 3) & 1) << 5 | 0x02);
    byte(((~v & 15) << 3) | 0x01); // W0, L0, pp 66
    byte(opc);
    if (m)
      modrm(x, *m);
    else
      byte(0xc0 | ((x & 7) << 3) | (rm_reg & 7));
  }

  void movaps(unsigned dst, unsigned src) { op_rr(0, false, {0x0f, 0x28}, dst, src); }
  /// movd r32 <- xmm / xmm <- r32.
  void movd_from_xmm(Reg r, unsigned x) { op_rr(0x66, false, {0x0f, 0x7e}, x, r); }
  void movd_to_xmm(unsigned x, Reg r) { op_rr(0x66, false, {0x0f, 0x6e}, x, r); }
  void ss_rr(uint8_t opc, unsigned x, unsigned y) { op_rr(0xf3, false, {0x0f, opc}, x, y); }
  void cvtsi2ss_r32(unsigned x, Reg r) { op_rr(0xf3, false, {0x0f, 0x2a}, x, r); }

  /// A forward jump (patched by bind()); returns its rel32's position.
  size_t jcc(Cond c) {
    byte(0x0f);
    byte(0x80 + c);
    u32(0);
    return here() - 4;
  }
  size_t jmp() {
    byte(0xe9);
    u32(0);
    return here() - 4;
  }
  /// A backward conditional jump to `target`.
  void jcc_to(Cond c, size_t target) {
    byte(0x0f);
    byte(0x80 + c);
    u32(static_cast<uint32_t>(static_cast<int64_t>(target) - static_cast<int64_t>(here() + 4)));
  }
  /// Points the jump whose rel32 is at `at` to `target` (default: here).
  void bind(size_t at, size_t target) {
    const auto rel =
        static_cast<uint32_t>(static_cast<int64_t>(target) - static_cast<int64_t>(at + 4));
    std::memcpy(&code[at], &rel, 4);
  }
  void bind(size_t at) { bind(at, here()); }
};

} // namespace simt::x86
