/* CSRs and traps: ecall, ebreak, illegal instructions, misaligned and faulting accesses go
   to the mtvec handler with the right mcause/mtval/mepc; mret; counters; FS; frm.
   Exits 0, or the number of the first failing check. */
#include "trap_vector.h"

#include <stdint.h>
#include <stdlib.h>

static int failed;
static void check(int n, int ok) {
  if (!failed && !ok)
    failed = n;
}

/* Runs `insn` (one instruction) and checks the trap it raised. */
#define EXPECT_TRAP(n, cause, insn, ...)                                                           \
  do {                                                                                             \
    uint32_t before_ = trap_count, at_;                                                            \
    __asm__ volatile("la %0, 1f\n1: " insn : "=&r"(at_) : __VA_ARGS__);                            \
    check(n, trap_count == before_ + 1 && trap_cause == (cause) && trap_epc == at_);               \
  } while (0)

static volatile uint32_t scratch[2];

int main(void) {
  install_trap_vector();
  check(1, CSR_READ(mtvec) == (uint32_t)(uintptr_t)trap_vector);

  EXPECT_TRAP(2, 11, "ecall", "i"(0));
  check(3, trap_tval == 0);
  EXPECT_TRAP(4, 3, "ebreak", "i"(0));
  check(5, trap_tval == trap_epc);
  EXPECT_TRAP(6, 2, ".word 0", "i"(0));
  check(7, trap_tval == 0);
  EXPECT_TRAP(8, 2, ".word 0xffffffff", "i"(0));
  check(9, trap_tval == 0xffffffffu);

  uintptr_t odd = (uintptr_t)&scratch[0] + 1;
  EXPECT_TRAP(10, 4, "lw zero, 0(%1)", "r"(odd));
  check(11, trap_tval == odd);
  EXPECT_TRAP(12, 6, "sw zero, 0(%1)", "r"(odd));
  check(13, trap_tval == odd);
  EXPECT_TRAP(14, 4, "lh zero, 0(%1)", "r"(odd));
  EXPECT_TRAP(15, 5, "lw zero, 0(%1)", "r"(0x20000000u));
  check(16, trap_tval == 0x20000000u);
  EXPECT_TRAP(17, 7, "sw zero, 0(%1)", "r"(0x20000000u));
  check(18, trap_tval == 0x20000000u);

  /* CSR access rules: read-only and unknown CSRs. */
  EXPECT_TRAP(19, 2, "csrw mhartid, %1", "r"(1));
  EXPECT_TRAP(20, 2, "csrr %1, 0x7ff", "r"(0));
  EXPECT_TRAP(21, 2, "csrw cycle, %1", "r"(0));
  check(22, CSR_READ(misa) == 0x40001120u);
  check(23, CSR_READ(mhartid) == 0 && CSR_READ(mvendorid) == 0);
  CSR_WRITE(mscratch, 0x12345678u);
  check(24, CSR_READ(mscratch) == 0x12345678u);

  /* Counters: CPI 1 in functional mode; writes are seen by the next instruction. */
  uint32_t a, b;
  __asm__ volatile("csrr %0, instret\n csrr %1, instret" : "=r"(a), "=r"(b));
  check(25, b - a == 1);
  __asm__ volatile("csrr %0, cycle\n csrr %1, cycle" : "=r"(a), "=r"(b));
  check(26, b - a == 1);
  __asm__ volatile("csrw minstret, %1\n csrr %0, minstret" : "=r"(a) : "r"(1000));
  check(27, a == 1000);
  __asm__ volatile("csrw mcycle, %1\n csrr %0, mcycle" : "=r"(a) : "r"(5000));
  check(28, a == 5000);
  check(29, CSR_READ(instreth) == 0 && CSR_READ(mcycleh) == 0);

  /* mstatus: trap entry moves MIE to MPIE and clears MIE; mret restores it. */
  __asm__ volatile("csrsi mstatus, 8");
  EXPECT_TRAP(30, 11, "ecall", "i"(0));
  check(31, (trap_status & 0x88u) == 0x80u);
  check(32, (CSR_READ(mstatus) & 0x8u) == 0x8u);
  __asm__ volatile("csrci mstatus, 8");
  check(33, (CSR_READ(mstatus) & 0x1800u) == 0x1800u); /* MPP = M */

  /* FS: an FP instruction dirties the state; FS = Off makes FP instructions illegal. */
  float x = 1.5f, y;
  __asm__ volatile("fadd.s %0, %1, %1" : "=f"(y) : "f"(x));
  check(34, (CSR_READ(mstatus) & 0x80006000u) == 0x80006000u);
  __asm__ volatile("csrc mstatus, %0" ::"r"(0x6000));
  EXPECT_TRAP(35, 2, "fadd.s ft0, ft1, ft2", "i"(0));
  EXPECT_TRAP(36, 2, "csrr %1, fcsr", "r"(0));
  EXPECT_TRAP(37, 2, "flw ft0, 0(%1)", "r"(&scratch[0]));
  __asm__ volatile("csrs mstatus, %0" ::"r"(0x2000));
  check(38, (CSR_READ(mstatus) & 0x80006000u) == 0x2000u);

  /* Reserved rounding modes are illegal, static (rm = 5) or dynamic (frm = 5). */
  EXPECT_TRAP(39, 2, ".insn r 0x53, 5, 0, ft0, ft1, ft2", "i"(0));
  CSR_WRITE(frm, 5);
  EXPECT_TRAP(40, 2, "fadd.s ft0, ft1, ft2, dyn", "i"(0));
  CSR_WRITE(frm, 0);
  CSR_WRITE(fcsr, 0xff);
  check(41, CSR_READ(fcsr) == 0xffu && CSR_READ(frm) == 7u && CSR_READ(fflags) == 0x1fu);
  CSR_WRITE(fcsr, 0);

  /* A jump to a misaligned target traps on the jump, with the target in mtval. */
  uint32_t target;
  __asm__ volatile("la %0, 2f\n addi %0, %0, 2\n" : "=r"(target));
  EXPECT_TRAP(42, 0, "jalr zero, 0(%1)\n nop\n2: nop", "r"(target));
  check(43, trap_tval == target);

  /* The host core has no accelerator: custom-0 words are illegal instructions. */
  EXPECT_TRAP(45, 2, ".insn r CUSTOM_0, 0, 0, a0, a1, a2", "i"(0));

  /* wfi with no interrupt enabled cannot sleep forever: it is a nop. */
  __asm__ volatile("wfi");
  check(44, trap_count == 20);
  (void)y;
  return failed;
}
