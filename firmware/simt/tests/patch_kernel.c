/* A SIMT kernel that rewrites its own code (tests/simt/test_simt_kernels.cpp), in an image of
   its own so that the other kernels' images keep their layout (and their timing figures). */
#include "kernel_funcs.h"
#include "simt.h"

#include <stdint.h>

/* Self-modifying code: k_patch_run's store rewrites the word two after it (at + 16: no symbol
   in between to end the run early), in the same sequential run, to "ret": the lanes must
   return there (a0 = v + 1), not run on (v + 1001). The store is not the first word, so that
   the run holds it wherever the run starts. */
uint32_t k_patch_run(uint32_t v, uint32_t word, void* at);
__asm__(".text\n"
        ".globl k_patch_run\n"
        ".type k_patch_run, @function\n"
        "k_patch_run:\n"
        "  addi a0, a0, 0\n"
        "  addi a0, a0, 0\n"
        "  sw a1, 16(a2)\n"
        "  addi a0, a0, 1\n"
        "  addi a0, a0, 1\n"
        "  addi a0, a0, 1000\n"
        "  ret\n"
        ".size k_patch_run, . - k_patch_run\n");
/* The store that ends a sequential run rewrites the conditional branch right after it (taken
   to a0 + 1000) into "addi a0, a0, 1": the lanes must run the new word (a0 = v + 1). */
uint32_t k_patch_branch_run(uint32_t v, uint32_t word, void* at);
__asm__(".text\n"
        ".globl k_patch_branch_run\n"
        ".type k_patch_branch_run, @function\n"
        "k_patch_branch_run:\n"
        "  addi a0, a0, 0\n"
        "  sw a1, 8(a2)\n"
        "  beq zero, zero, 1f\n"
        "  ret\n"
        "1:\n"
        "  addi a0, a0, 1000\n"
        "  ret\n"
        ".size k_patch_branch_run, . - k_patch_branch_run\n");
SIMT_KERNEL(k_patch);
void k_patch(void* arg) {
  const KernelArgs* a = (const KernelArgs*)arg;
  const uint32_t t = simt_thread_id();
  const uint32_t r = k_patch_run(t, 0x00008067u /* ret */, (void*)k_patch_run);
  ((uint32_t*)a->out)[t] =
      k_patch_branch_run(r, 0x00150513u /* addi a0, a0, 1 */, (void*)k_patch_branch_run);
}
