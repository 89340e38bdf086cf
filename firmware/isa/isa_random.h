/* The ISA differential test: random RV32IMF + Zicsr instruction bodies (gen_isa_random.py,
   generated at build time) run by every thread from its own initial registers and scratch
   words; the final registers, fcsr and scratch words are compared with QEMU's (Linux user
   mode) by tests/support/isa_random_reference.h, on the host core and on SIMT lanes, where
   the bodies' random forward branches diverge the lanes. Shared by C (firmware) and C++. */
#ifndef GRUG_ISA_RANDOM_H
#define GRUG_ISA_RANDOM_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ISA_RANDOM_BODIES 4u /* gen_isa_random.py: BODIES */
/* Two waves over the SIMT tests' 64 thread slots, the last warp partial. */
#define ISA_RANDOM_THREADS 77u
#define ISA_RANDOM_SCRATCH_WORDS 64u /* gen_isa_random.py: SCRATCH_WORDS */

/* What a body leaves (gen_isa_random.py writes these offsets). The reserved registers' slots
   (x2-x4 sp gp tp, x8 s0, x10 a0) and x0's keep what the runner put there: 0. */
typedef struct {
  uint32_t x[32];
  uint32_t f[32];
  uint32_t fcsr;
  uint32_t pad;
  uint32_t scratch[ISA_RANDOM_SCRATCH_WORDS];
} IsaRandomState;

#define ISA_RANDOM_STATES (ISA_RANDOM_THREADS * ISA_RANDOM_BODIES)

/* isa_random.c: runs every body for `thread` into out[0 .. ISA_RANDOM_BODIES). */
void isa_random_thread(uint32_t thread, IsaRandomState* out);

#ifdef __cplusplus
}
#endif

#endif
