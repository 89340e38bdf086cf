/* A conformance suite's reset sequence on a machine-mode-only hart: mtvec points just past each
   CSR write, so a CSR the hart lacks (satp, medeleg, mideleg, mnstatus) traps into the next
   instruction, with no mret between the traps; the PMP CSRs are WARL (no entries: they read 0
   and ignore writes, no trap). Prints what it saw and exits through HTIF tohost: 0, or the number
   of the first failing check. */
#define CHECK_PROGRAM "reset_csrs"
#include "check.h"
#include "runtime.h"
#include "trap_vector.h"

#include <stdint.h>
#include <stdio.h>

/* Writes `value` to CSR `csr` with mtvec at the next instruction and mcause cleared: the
   mcause read there is 2 (illegal instruction) when the write trapped, else 0. `at` gets the
   write's address (mepc when it trapped). */
#define WRITE_INTO_NEXT(csr, value, at)                                                            \
  ({                                                                                               \
    uint32_t cause_;                                                                               \
    __asm__ volatile("la t0, 1f\n"                                                                 \
                     "csrw mtvec, t0\n"                                                            \
                     "csrw mcause, zero\n"                                                         \
                     "la %1, 2f\n"                                                                 \
                     "2: csrw " #csr ", %2\n"                                                      \
                     "1: csrr %0, mcause\n"                                                        \
                     : "=&r"(cause_), "=&r"(at)                                                    \
                     : "r"((uint32_t)(value))                                                      \
                     : "t0", "memory");                                                            \
    cause_;                                                                                        \
  })

int main(void) {
  uint32_t at = 0;
  unsigned traps = 0;
  /* The reset sequence: address translation off, PMP open, no delegation, NMIs enabled. */
  uint32_t c = WRITE_INTO_NEXT(satp, 0, at);
  CHECK(c == 2 && CSR_READ(mepc) == at);
  traps += c != 0;
  CHECK(WRITE_INTO_NEXT(pmpaddr0, 0xffffffffu, at) == 0);
  CHECK(WRITE_INTO_NEXT(pmpcfg0, 0x1f, at) == 0); /* NAPOT, R W X */
  CHECK(CSR_READ(pmpaddr0) == 0 && CSR_READ(pmpcfg0) == 0);
  CHECK(WRITE_INTO_NEXT(pmpcfg3, 0x1f, at) == 0 && WRITE_INTO_NEXT(pmpaddr15, 1, at) == 0);
  CHECK(CSR_READ(pmpcfg3) == 0 && CSR_READ(pmpaddr15) == 0);
  c = WRITE_INTO_NEXT(medeleg, 0, at);
  CHECK(c == 2 && CSR_READ(mepc) == at);
  traps += c != 0;
  c = WRITE_INTO_NEXT(mideleg, 0, at);
  CHECK(c == 2 && CSR_READ(mepc) == at);
  traps += c != 0;
  c = WRITE_INTO_NEXT(0x744, 8, at); /* mnstatus.NMIE (Smrnmi) */
  CHECK(c == 2 && CSR_READ(mepc) == at && CSR_READ(mtval) != 0);
  traps += c != 0;
  /* Still in the first trap's "handler" (no mret): an ecall is taken like any other trap. */
  install_trap_vector();
  const uint32_t before = trap_count;
  __asm__ volatile("ecall");
  CHECK(trap_count == before + 1 && trap_cause == 11);
  printf("reset sequence: %u CSR writes trapped, PMP reads 0\n", traps);
  grug_exit_tohost(0);
}
