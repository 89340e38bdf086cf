/* Lane-dependent control flow for the SIMT tests: plain C compiled both into the kernels
   (firmware/simt/tests/test_kernels.c) and natively into tests/simt, which compares every lane's
   result with the host's. KFUNC keeps each a real call in the kernel image. */
#ifndef GRUG_SIMT_KERNEL_FUNCS_H
#define GRUG_SIMT_KERNEL_FUNCS_H

#include <stdint.h>

#define KFUNC static __attribute__((noinline, unused))

/* Kernel arguments: addresses of the input and output arrays and the element count. */
typedef struct {
  uint32_t in;  /* uint32_t[n] */
  uint32_t out; /* uint32_t[n * KERNEL_RESULTS] */
  uint32_t n;
  uint32_t pad;
} KernelArgs;
#ifdef __cplusplus
static_assert(sizeof(KernelArgs) == 16, "KernelArgs layout");
#else
_Static_assert(sizeof(KernelArgs) == 16, "KernelArgs layout");
#endif
#define KERNEL_RESULTS 8

KFUNC uint32_t k_nested_if(uint32_t x) {
  uint32_t r;
  if (x & 1) {
    if (x & 2)
      r = x * 3 + 1;
    else
      r = x ^ 0x55u;
  } else {
    if (x % 3 == 0)
      r = x / 3;
    else if (x % 5 == 0)
      r = x * 7;
    else
      r = x + 11;
  }
  return r;
}

/* A loop whose trip count depends on the lane's value. */
KFUNC uint32_t k_collatz(uint32_t x) {
  uint32_t steps = 0;
  x = x % 97 + 1;
  while (x != 1) {
    x = (x & 1) ? 3 * x + 1 : x / 2;
    ++steps;
  }
  return steps;
}

/* Early returns from inside a loop. */
KFUNC uint32_t k_early_return(uint32_t x) {
  if (x < 3)
    return 1000 + x;
  for (uint32_t i = 2; i * i <= x; ++i)
    if (x % i == 0)
      return i;
  return 0;
}

/* Recursion with a lane-dependent depth. */
KFUNC uint32_t k_fib(uint32_t n) {
  return n < 2 ? n : k_fib(n - 1) + k_fib(n - 2);
}

/* A dense switch: GCC emits a jump table (an indirect jump through .rodata). */
KFUNC uint32_t k_switch(uint32_t x, uint32_t y) {
  switch (x % 11) {
  case 0:
    return y + 1;
  case 1:
    return y * 5;
  case 2:
    return y ^ 0xdeadu;
  case 3:
    return y >> 3;
  case 4:
    return y - 77;
  case 5:
    return y * y;
  case 6:
    return ~y;
  case 7:
    return y | 0x1010u;
  case 8:
    return y & 0xff0u;
  case 9:
    return (y << 4) + 9;
  default:
    return 42;
  }
}

/* Floating point with a data-dependent branch, compared bit-exactly with the host: a fused
   multiply-add where one is meant (fmadd.s), separate roundings elsewhere (the kernels are
   built with -ffp-contract=off, like the host). */
KFUNC uint32_t k_float(uint32_t x) {
  const float f = __builtin_fmaf((float)(x % 1000), 0.37f, -50.0f);
  float r;
  if (f < 0.0f)
    r = -f * 1.5f + 2.0f;
  else
    r = f / 3.0f;
  union {
    float f;
    uint32_t u;
  } u = {r};
  return u.u;
}

/* Straight-line work every lane runs after the join of a divergent if/else. */
KFUNC uint32_t k_joined(uint32_t v) {
  uint32_t h = v * 2654435761u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  return h ^ (h >> 15);
}

KFUNC uint32_t k_diverge_then_join(uint32_t t) {
  uint32_t v;
  if (t & 1)
    v = t * 3;
  else
    v = t + 100;
  return k_joined(v);
}

/* The same join without a tail call: the call follows the join inside the function. */
KFUNC uint32_t k_joined2(uint32_t v) {
  uint32_t h = v ^ 0x9e3779b9u;
  h *= 0x85ebca6bu;
  return h ^ (h >> 16);
}

KFUNC uint32_t k_diverge_join_call(uint32_t t) {
  uint32_t v;
  if (t & 2)
    v = t * 5;
  else
    v = t ^ 0x77u;
  return k_joined2(v) + t;
}

/* All results of one element, in output order. */
static inline void kernel_compute(uint32_t t, uint32_t x, uint32_t* out) {
  out[0] = k_nested_if(x);
  out[1] = k_collatz(x);
  out[2] = k_early_return(x);
  out[3] = k_fib(x % 13);
  out[4] = k_switch(x, t);
  out[5] = k_float(x);
  out[6] = k_diverge_then_join(t);
  out[7] = t;
}

#endif
