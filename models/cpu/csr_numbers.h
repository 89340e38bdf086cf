#pragma once
/// CSR numbers and bit fields of the implemented machine-mode CSRs (privileged spec 1.12).

#include <cstdint>

namespace cpu {

// clang-format off
#define GRUG_CPU_CSRS(X)                                                                           \
  X(FFLAGS, 0x001, "fflags") X(FRM, 0x002, "frm") X(FCSR, 0x003, "fcsr")                            \
  X(MSTATUS, 0x300, "mstatus") X(MISA, 0x301, "misa") X(MIE, 0x304, "mie")                         \
  X(MTVEC, 0x305, "mtvec") X(MSTATUSH, 0x310, "mstatush") X(MSCRATCH, 0x340, "mscratch")           \
  X(MEPC, 0x341, "mepc") X(MCAUSE, 0x342, "mcause") X(MTVAL, 0x343, "mtval") X(MIP, 0x344, "mip")  \
  X(MCYCLE, 0xb00, "mcycle") X(MINSTRET, 0xb02, "minstret") X(MCYCLEH, 0xb80, "mcycleh")           \
  X(MINSTRETH, 0xb82, "minstreth") X(CYCLE, 0xc00, "cycle") X(INSTRET, 0xc02, "instret")           \
  X(CYCLEH, 0xc80, "cycleh") X(INSTRETH, 0xc82, "instreth") X(MVENDORID, 0xf11, "mvendorid")       \
  X(MARCHID, 0xf12, "marchid") X(MIMPID, 0xf13, "mimpid") X(MHARTID, 0xf14, "mhartid")
// clang-format on

namespace csr {
#define CSR_ENUM(id, num, name) constexpr uint32_t id = num;
GRUG_CPU_CSRS(CSR_ENUM)
#undef CSR_ENUM
} // namespace csr

namespace csr {
/// Physical memory protection (privileged spec 1.12, 3.7): pmpcfg0..15 and pmpaddr0..63. The
/// hart has no PMP entries, so every one of them is WARL read-only zero: reads give 0, writes
/// are ignored (they do not trap).
constexpr uint32_t PMPCFG0 = 0x3a0;
constexpr uint32_t PMPCFG_COUNT = 16;
constexpr uint32_t PMPADDR0 = 0x3b0;
constexpr uint32_t PMPADDR_COUNT = 64;
constexpr bool is_pmp(uint32_t num) {
  return (num - PMPCFG0) < PMPCFG_COUNT || (num - PMPADDR0) < PMPADDR_COUNT;
}
} // namespace csr

namespace mstatus {
constexpr uint32_t MIE = 1u << 3;
constexpr uint32_t MPIE = 1u << 7;
constexpr uint32_t MPP = 3u << 11; ///< hardwired to M (only M-mode exists)
constexpr uint32_t FS = 3u << 13;
constexpr uint32_t FS_DIRTY = 3u << 13;
constexpr uint32_t SD = 1u << 31;
constexpr uint32_t WRITABLE = MIE | MPIE | FS;
} // namespace mstatus

namespace irq {
constexpr uint32_t MSI = 1u << 3;
constexpr uint32_t MTI = 1u << 7;
constexpr uint32_t MEI = 1u << 11;
constexpr uint32_t MIE_WRITABLE = MSI | MTI | MEI;
} // namespace irq

/// mcause values of synchronous exceptions.
enum class Exception : uint32_t {
  INSN_MISALIGNED = 0,
  INSN_ACCESS = 1,
  ILLEGAL_INSN = 2,
  BREAKPOINT = 3,
  LOAD_MISALIGNED = 4,
  LOAD_ACCESS = 5,
  STORE_MISALIGNED = 6,
  STORE_ACCESS = 7,
  ECALL_M = 11,
};
constexpr uint32_t MCAUSE_INTERRUPT = 1u << 31;
constexpr uint32_t MISA_VALUE = (1u << 30) | (1u << 8) | (1u << 12) | (1u << 5); ///< RV32 I M F

const char* exception_name(Exception e);

} // namespace cpu
