/* The random instruction bodies under QEMU's Linux user mode (qemu-riscv32), the reference:
   every thread's states to stdout as raw little-endian words (linux_user.c). */
#include "isa_random.h"
#include "linux_user.h"

static IsaRandomState states[ISA_RANDOM_STATES];

const void* linux_main(unsigned long* size) {
  for (uint32_t t = 0; t < ISA_RANDOM_THREADS; ++t)
    isa_random_thread(t, &states[t * ISA_RANDOM_BODIES]);
  *size = sizeof states;
  return states;
}
