/* The test trap handler of trap_vector.S and what it records. */
#ifndef GRUG_TEST_TRAP_VECTOR_H
#define GRUG_TEST_TRAP_VECTOR_H
#include <stdint.h>

void trap_vector(void);
extern volatile uint32_t trap_cause, trap_tval, trap_epc, trap_status, trap_count;

#define CSR_READ(name)                                                                             \
  ({                                                                                               \
    uint32_t v_;                                                                                   \
    __asm__ volatile("csrr %0, " #name : "=r"(v_));                                                \
    v_;                                                                                            \
  })
#define CSR_WRITE(name, v) __asm__ volatile("csrw " #name ", %0" ::"r"((uint32_t)(v)))

static inline void install_trap_vector(void) {
  CSR_WRITE(mtvec, (uint32_t)(uintptr_t)trap_vector);
}
#endif
