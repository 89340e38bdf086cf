#pragma once
/// Registers as data: the constexpr description a vp::RegisterBank is built from. The tables
/// in models/<block>/generated/<block>_regs.h (from SystemRDL) are arrays of these.

#include <cstddef>
#include <cstdint>

namespace vp {

/// Software access policy of a field (SystemRDL sw / onread / onwrite in brackets).
enum class Access : uint8_t {
  RO,   ///< read-only; a write to a register with only RO fields is a command error (sw=r)
  RW,   ///< read-write (sw=rw)
  WO,   ///< write-only; reads as 0 (sw=w)
  W1C,  ///< readable; writing 1 clears a bit, 0 leaves it (sw=rw, onwrite=woclr)
  W1S,  ///< readable; writing 1 sets a bit, 0 leaves it (sw=rw, onwrite=woset)
  WCLR, ///< readable; any write clears the whole field (sw=rw, onwrite=wclr)
  RCLR, ///< read-only; a bus read returns the value and clears the field (sw=r, onread=rclr)
};

/// One field: bits [lsb, lsb + width) of a 32-bit register.
struct FieldSpec {
  const char* name;
  uint8_t lsb;
  uint8_t width;
  Access access;
  bool singlepulse; ///< written 1s hold only during the write (SystemRDL singlepulse)
  uint32_t reset;   ///< field value at reset, not shifted

  constexpr uint32_t mask() const {
    return (width >= 32 ? 0xffffffffu : ((1u << width) - 1u)) << lsb;
  }
};

/// One register, or an array of `count` registers `stride` bytes apart. A register without
/// fields is one 32-bit field of policy `access`; with fields, `access` is unused.
struct RegisterSpec {
  const char* name;
  uint32_t offset; ///< byte offset in the block
  uint32_t reset;  ///< whole-register reset value (fields' resets, shifted and merged)
  Access access;
  uint32_t count; ///< 1 for a plain register
  uint32_t stride;
  const FieldSpec* fields;
  size_t num_fields;
  const char* desc;
};

/// A block: the registers of one address map (a SystemRDL addrmap).
struct RegisterBlockSpec {
  const char* name;
  uint32_t size; ///< bytes the block decodes (accesses beyond any register are unmapped)
  const RegisterSpec* registers;
  size_t num_registers;
};

} // namespace vp
