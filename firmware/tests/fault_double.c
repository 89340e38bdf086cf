/* The trap handler itself traps, at its first word and forever: no progress is possible, and
   the simulator reports a runaway (host.max_repeated_traps; docs/isa.md "Faults"). */
#include <stdint.h>

void bad_handler(void);
__asm__(".align 4\n bad_handler: .word 0\n");

int main(void) {
  __asm__ volatile("csrw mtvec, %0\n ecall" ::"r"((uint32_t)(uintptr_t)bad_handler));
  return 0;
}
