/* SIMT cluster runtime interface shared by the kernels and the model (models/simt/):
   identity CSRs, the thread-exit CSR, the per-lane stack convention and the kernel entry
   macro. docs/simt.md describes the execution model. */
#ifndef GRUG_SIMT_H
#define GRUG_SIMT_H

/* Identity CSRs, custom read-only space (bits 11:10 = 3): csrr only. (No integer suffixes:
   the numbers are also pasted into assembly.) */
#define SIMT_CSR_THREAD_ID 0xCC0    /* global thread id, 0 .. THREAD_COUNT-1 */
#define SIMT_CSR_LANE_ID 0xCC1      /* lane within the warp */
#define SIMT_CSR_WARP_ID 0xCC2      /* warp within the core */
#define SIMT_CSR_CORE_ID 0xCC3      /* core within the cluster */
#define SIMT_CSR_THREAD_COUNT 0xCC4 /* threads of the launch */
#define SIMT_CSR_WARP_SIZE 0xCC5    /* threads per warp */
#define SIMT_CSR_NUM_CORES 0xCC6    /* cores of the cluster */
#define SIMT_CSR_NUM_WARPS 0xCC7    /* resident warps per core */
#define SIMT_CSR_ACTIVE_MASK 0xCC8  /* lanes executing this instruction (bit i: lane i) */
/* Thread exit, custom machine read-write space: a write ends the calling thread. */
#define SIMT_CSR_EXIT 0x7C0

/* Every thread starts with sp = SIMT_STACK_VBASE + SIMT_STACK_VSIZE, the top of its private
   stack: the virtual range [top - simt.stack_bytes, top) is translated per lane into the
   lane-interleaved local memory at PLATFORM_SIMT_STACK_BASE; the rest of the region faults
   (stack overflow). */
#define SIMT_STACK_VBASE 0x88000000u
#define SIMT_STACK_VSIZE 0x08000000u

#define SIMT_STR2(x) #x
#define SIMT_STR(x) SIMT_STR2(x)

#ifndef __ASSEMBLER__
#include <stdint.h>

static inline uint32_t simt_thread_id(void) {
  uint32_t v;
  __asm__ volatile("csrr %0, " SIMT_STR(SIMT_CSR_THREAD_ID) : "=r"(v));
  return v;
}
static inline uint32_t simt_lane_id(void) {
  uint32_t v;
  __asm__ volatile("csrr %0, " SIMT_STR(SIMT_CSR_LANE_ID) : "=r"(v));
  return v;
}
static inline uint32_t simt_warp_id(void) {
  uint32_t v;
  __asm__ volatile("csrr %0, " SIMT_STR(SIMT_CSR_WARP_ID) : "=r"(v));
  return v;
}
static inline uint32_t simt_core_id(void) {
  uint32_t v;
  __asm__ volatile("csrr %0, " SIMT_STR(SIMT_CSR_CORE_ID) : "=r"(v));
  return v;
}
static inline uint32_t simt_thread_count(void) {
  uint32_t v;
  __asm__ volatile("csrr %0, " SIMT_STR(SIMT_CSR_THREAD_COUNT) : "=r"(v));
  return v;
}
static inline uint32_t simt_warp_size(void) {
  uint32_t v;
  __asm__ volatile("csrr %0, " SIMT_STR(SIMT_CSR_WARP_SIZE) : "=r"(v));
  return v;
}
static inline uint32_t simt_active_mask(void) {
  uint32_t v;
  __asm__ volatile("csrr %0, " SIMT_STR(SIMT_CSR_ACTIVE_MASK) : "=r"(v));
  return v;
}
/* Ends the calling thread (the other threads of its warp go on). */
static inline __attribute__((noreturn)) void simt_exit(void) {
  __asm__ volatile("csrw " SIMT_STR(SIMT_CSR_EXIT) ", zero");
  __builtin_unreachable();
}

/* SIMT_KERNEL(fn) emits the entry point fn_entry for `void fn(void* arg)`: the address the
   host writes to ENTRY_PC. It sets gp, enables the FPU, calls fn with a0 = ARG_PTR (sp is
   already the thread's stack top) and exits the thread when fn returns. */
#define SIMT_KERNEL(fn)                                                                            \
  void fn(void* arg);                                                                              \
  __asm__(".pushsection .text.simt_entry,\"ax\",@progbits\n"                                       \
          ".globl " #fn "_entry\n"                                                                 \
          ".type " #fn "_entry, @function\n" #fn "_entry:\n"                                       \
          ".option push\n.option norelax\nla gp, __global_pointer$\n.option pop\n"                 \
          "li t0, 0x2000\ncsrs mstatus, t0\n"                                                      \
          "call " #fn "\n"                                                                         \
          "csrw " SIMT_STR(SIMT_CSR_EXIT) ", zero\n"                                               \
                                          ".size " #fn "_entry, . - " #fn "_entry\n"               \
                                          ".popsection\n")
#endif

#endif
