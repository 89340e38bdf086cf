/* wfi sleeps until the machine external interrupt arrives (the test bench raises it at
   10 us); the handler checks mcause and that time passed, then exits. */
#include "trap_vector.h"

#include <stdint.h>
#include <stdlib.h>

static volatile int sleeping;

void irq_handler(void) {
  const uint32_t cause = CSR_READ(mcause);
  const uint32_t cycles = CSR_READ(mcycle);
  int code = 0;
  if (cause != 0x8000000bu)
    code = 1;
  else if (!sleeping)
    code = 2;
  else if (cycles < 10000) /* 10 us at 1 GHz */
    code = 3;
  exit(code);
}

int main(void) {
  install_trap_vector();
  CSR_WRITE(mie, 1u << 11);
  __asm__ volatile("csrsi mstatus, 8");
  sleeping = 1;
  for (int i = 0; i < 3; ++i)
    __asm__ volatile("wfi");
  return 4; /* woke without the interrupt being taken */
}
