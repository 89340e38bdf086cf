/* SIMT thread start-up at the image's ELF entry: every thread begins here with a0 = ARG_PTR
   and sp at the top of its private stack (the cluster sets both). gp, the FPU, then
   simt_main(arg); returning from it ends the thread. Images with several kernels use the
   SIMT_KERNEL entries of firmware/include/simt.h instead; simt_main is then optional. */
#include "simt.h"
    .section .text.init, "ax"
    .globl _simt_start
    .type _simt_start, @function
    .weak simt_main
_simt_start:
    .option push
    .option norelax
    la      gp, __global_pointer$
    .option pop
    li      t0, 0x2000          /* mstatus.FS = Initial: enable the FPU */
    csrs    mstatus, t0
    la      t0, simt_main
    beqz    t0, 1f
    jalr    t0
1:  csrw    SIMT_CSR_EXIT, zero
    .size _simt_start, . - _simt_start
