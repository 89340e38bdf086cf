/* SIMT test kernels (tests/simt): every thread computes kernel_compute() for its element. */
#include "grug_insn.h"
#include "kernel_funcs.h"
#include "simt.h"

SIMT_KERNEL(k_all);
void k_all(void* arg) {
  const KernelArgs* a = (const KernelArgs*)arg;
  const uint32_t t = simt_thread_id();
  if (t >= a->n)
    return;
  const uint32_t* in = (const uint32_t*)a->in;
  uint32_t* out = (uint32_t*)a->out + t * KERNEL_RESULTS;
  uint32_t r[KERNEL_RESULTS]; /* on the lane's private stack */
  kernel_compute(t, in[t], r);
  for (int i = 0; i < KERNEL_RESULTS; ++i)
    out[i] = r[i];
}

/* Only divergent if/elses and the calls after their joins (a tail call and a plain call). */
SIMT_KERNEL(k_join);
void k_join(void* arg) {
  const KernelArgs* a = (const KernelArgs*)arg;
  const uint32_t t = simt_thread_id();
  ((uint32_t*)a->out)[t] = k_diverge_then_join(t);
  ((uint32_t*)a->out)[a->n + t] = k_diverge_join_call(t);
}

/* Thread identity: thread id, lane, warp, core, count, warp size, active mask. */
SIMT_KERNEL(k_identity);
void k_identity(void* arg) {
  const KernelArgs* a = (const KernelArgs*)arg;
  const uint32_t t = simt_thread_id();
  uint32_t* out = (uint32_t*)a->out + t * KERNEL_RESULTS;
  out[0] = t;
  out[1] = simt_lane_id();
  out[2] = simt_warp_id();
  out[3] = simt_core_id();
  out[4] = simt_thread_count();
  out[5] = simt_warp_size();
  out[6] = simt_active_mask();
  uint32_t sp;
  __asm__ volatile("mv %0, sp" : "=r"(sp));
  out[7] = sp;
}

/* Faults: lane 5 of the first warp executes an illegal instruction, loads from an unmapped
   address, or every lane loops forever. */
SIMT_KERNEL(k_illegal);
void k_illegal(void* arg) {
  (void)arg;
  if (simt_thread_id() == 5)
    __asm__ volatile(".word 0");
}

SIMT_KERNEL(k_bad_load);
void k_bad_load(void* arg) {
  const KernelArgs* a = (const KernelArgs*)arg;
  if (simt_thread_id() == 5)
    ((uint32_t*)a->out)[0] = *(volatile uint32_t*)0x40000000u;
}

SIMT_KERNEL(k_bus_error);
void k_bus_error(void* arg) {
  const KernelArgs* a = (const KernelArgs*)arg;
  if (simt_thread_id() == 5)
    *(volatile uint32_t*)0x50000010u = ((uint32_t*)a->out)[0];
}

SIMT_KERNEL(k_runaway);
void k_runaway(void* arg) {
  volatile uint32_t* p = (volatile uint32_t*)((const KernelArgs*)arg)->out;
  for (;;)
    *p += 1;
}

/* Unbounded recursion runs off the thread's stack. */
KFUNC uint32_t k_deep(uint32_t n) {
  volatile uint32_t pad[16];
  pad[n & 15] = n;
  return n == 0xffffffffu ? 0 : k_deep(n + 1) + pad[3];
}
SIMT_KERNEL(k_stack_overflow);
void k_stack_overflow(void* arg) {
  ((uint32_t*)((const KernelArgs*)arg)->out)[simt_thread_id()] = k_deep(0);
}

/* The accelerator port: rays per lane, grug.trav by two of every three threads. */
SIMT_KERNEL(k_grug);
void k_grug(void* arg) {
  const KernelArgs* a = (const KernelArgs*)arg;
  const uint32_t t = simt_thread_id();
  const float ft = (float)t;
  grug_set_origin(ft, 2.0f * ft, -ft);
  grug_set_direction(1.0f, 0.5f, 0.25f);
  uint32_t group = 0xffffffffu;
  if (t % 3 != 0)
    group = grug_trav(0.5f * ft);
  ((uint32_t*)a->out)[t] = group;
}

/* Half the threads exit inside a callee, the others return from it: the return is the
   reconvergence point and the exiting side never arrives. */
KFUNC uint32_t k_exit_or_return(uint32_t t) {
  if (t & 1)
    simt_exit();
  return t * 7 + 1;
}
SIMT_KERNEL(k_exit_half);
void k_exit_half(void* arg) {
  const KernelArgs* a = (const KernelArgs*)arg;
  const uint32_t t = simt_thread_id();
  const uint32_t v = k_exit_or_return(t);
  ((uint32_t*)a->out)[t] = v + simt_active_mask();
}
