/* A SIMT kernel for MinSP-PC's priority after a write of sp (tests/simt/test_simt_kernels.cpp),
   in an image of its own so that the other kernels' images keep their layout (and their timing
   figures). */
#include "kernel_funcs.h"
#include "simt.h"

#include <stdint.h>

/* As hand-written code may do it: the odd threads run one step in a deeper frame, then raise
   sp back to the even threads' in straight-line code that reaches the even threads' pc, where
   the selection takes them in. Out: 4 for an even thread, 5 for an odd one. */
SIMT_KERNEL(k_sp_rejoin);
void k_sp_rejoin(void* arg) {
  const KernelArgs* a = (const KernelArgs*)arg;
  const uint32_t t = simt_thread_id();
  uint32_t n = 0;
  __asm__ volatile("andi t0, %1, 1\n"
                   "beqz t0, 2f\n"
                   "addi sp, sp, -16\n"
                   "j 1f\n" /* the next instructions start with the deeper sp */
                   "1: addi sp, sp, 16\n"
                   "addi %0, %0, 1\n"
                   "2: addi %0, %0, 1\n"
                   "addi %0, %0, 1\n"
                   "addi %0, %0, 1\n"
                   "addi %0, %0, 1\n"
                   : "+r"(n)
                   : "r"(t)
                   : "t0");
  ((uint32_t*)a->out)[t] = n;
}
