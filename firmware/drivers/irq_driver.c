/* Interrupt-controller and host-core interrupt driver (irq_driver.h). Controller registers
   are reached only through the generated irq_controller_regs_t layout, one aligned 32-bit
   volatile access each. */
#include "irq_driver.h"

#include "platform_map.h"

#include <stddef.h>

/* The controller's fields are sources 0..n-1, and the platform numbers them the same way. */
_Static_assert(IRQ_SOURCE_MASK == (1u << IRQ_SOURCE_COUNT) - 1u, "IRQ_SOURCE_COUNT");
_Static_assert(IRQ_CONTROLLER_REGS__ENABLE__SIMT_bm == 1u << PLATFORM_IRQ_SIMT, "SIMT source");
_Static_assert(IRQ_CONTROLLER_REGS__ENABLE__GRUG_bm == 1u << PLATFORM_IRQ_GRUG, "GrUG source");
_Static_assert(IRQ_CONTROLLER_REGS__PENDING__SIMT_bm == IRQ_CONTROLLER_REGS__ENABLE__SIMT_bm &&
                   IRQ_CONTROLLER_REGS__ACK__SIMT_bm == IRQ_CONTROLLER_REGS__ENABLE__SIMT_bm &&
                   IRQ_CONTROLLER_REGS__PENDING__GRUG_bm == IRQ_CONTROLLER_REGS__ENABLE__GRUG_bm &&
                   IRQ_CONTROLLER_REGS__ACK__GRUG_bm == IRQ_CONTROLLER_REGS__ENABLE__GRUG_bm,
               "one bit per source in every register");

static inline uint32_t mmio_read(const volatile uint32_t* reg) {
  return *reg;
}

static inline void mmio_write(volatile uint32_t* reg, uint32_t value) {
  *reg = value;
}

static inline bool valid(const IrqController* ctrl, uint32_t source) {
  return ctrl != NULL && ctrl->regs != NULL && source < IRQ_SOURCE_COUNT;
}

const char* irq_status_name(IrqStatus status) {
  switch (status) {
  case IRQ_OK:
    return "IRQ_OK";
  case IRQ_ERR_ARGUMENT:
    return "IRQ_ERR_ARGUMENT";
  case IRQ_ERR_LINE_HIGH:
    return "IRQ_ERR_LINE_HIGH";
  }
  return "IRQ_ERR_?";
}

IrqStatus irq_init(IrqController* ctrl, uintptr_t base) {
  if (ctrl == NULL || base == 0)
    return IRQ_ERR_ARGUMENT;
  ctrl->regs = (volatile irq_controller_regs_t*)base;
  mmio_write(&ctrl->regs->ENABLE, 0);
  mmio_write(&ctrl->regs->ACK, IRQ_SOURCE_MASK);
  return IRQ_OK;
}

IrqStatus irq_enable_source(IrqController* ctrl, uint32_t source) {
  if (!valid(ctrl, source))
    return IRQ_ERR_ARGUMENT;
  mmio_write(&ctrl->regs->ENABLE,
             (mmio_read(&ctrl->regs->ENABLE) | (1u << source)) & IRQ_SOURCE_MASK);
  return IRQ_OK;
}

IrqStatus irq_disable_source(IrqController* ctrl, uint32_t source) {
  if (!valid(ctrl, source))
    return IRQ_ERR_ARGUMENT;
  mmio_write(&ctrl->regs->ENABLE,
             mmio_read(&ctrl->regs->ENABLE) & ~(1u << source) & IRQ_SOURCE_MASK);
  return IRQ_OK;
}

bool irq_source_enabled(const IrqController* ctrl, uint32_t source) {
  return valid(ctrl, source) && (irq_enabled_mask(ctrl) & (1u << source)) != 0;
}

uint32_t irq_enabled_mask(const IrqController* ctrl) {
  return mmio_read(&ctrl->regs->ENABLE) & IRQ_SOURCE_MASK;
}

uint32_t irq_pending_mask(const IrqController* ctrl) {
  return mmio_read(&ctrl->regs->PENDING) & IRQ_SOURCE_MASK;
}

uint32_t irq_raw_mask(const IrqController* ctrl) {
  return mmio_read(&ctrl->regs->RAW) & IRQ_SOURCE_MASK;
}

uint32_t irq_claim(const IrqController* ctrl) {
  const uint32_t active = irq_pending_mask(ctrl) & irq_enabled_mask(ctrl);
  return active == 0 ? IRQ_NO_SOURCE : (uint32_t)__builtin_ctz(active);
}

IrqStatus irq_ack(IrqController* ctrl, uint32_t source) {
  if (!valid(ctrl, source))
    return IRQ_ERR_ARGUMENT;
  const uint32_t bit = 1u << source;
  bool high = true;
  for (uint32_t poll = 0; poll < IRQ_ACK_MAX_POLLS && high; ++poll)
    high = (irq_raw_mask(ctrl) & bit) != 0;
  mmio_write(&ctrl->regs->ACK, bit);
  return high ? IRQ_ERR_LINE_HIGH : IRQ_OK;
}

void irq_external_enable(void) {
  __asm__ volatile("csrs mie, %0" ::"r"(IRQ_MIE_MEIE));
}

void irq_external_disable(void) {
  __asm__ volatile("csrc mie, %0" ::"r"(IRQ_MIE_MEIE));
}

bool irq_external_enabled(void) {
  uint32_t mie;
  __asm__ volatile("csrr %0, mie" : "=r"(mie));
  return (mie & IRQ_MIE_MEIE) != 0;
}

void irq_global_enable(void) {
  __asm__ volatile("csrs mstatus, %0" ::"r"(IRQ_MSTATUS_MIE) : "memory");
}

uint32_t irq_global_disable(void) {
  uint32_t previous;
  __asm__ volatile("csrrc %0, mstatus, %1" : "=r"(previous) : "r"(IRQ_MSTATUS_MIE) : "memory");
  return previous & IRQ_MSTATUS_MIE;
}

void irq_global_restore(uint32_t previous) {
  if (previous & IRQ_MSTATUS_MIE)
    irq_global_enable();
}

bool irq_global_enabled(void) {
  uint32_t mstatus;
  __asm__ volatile("csrr %0, mstatus" : "=r"(mstatus));
  return (mstatus & IRQ_MSTATUS_MIE) != 0;
}

IrqStatus irq_set_trap_vector(void (*vector)(void)) {
  const uint32_t address = (uint32_t)(uintptr_t)vector;
  if (address == 0 || (address & 3u) != 0)
    return IRQ_ERR_ARGUMENT;
  __asm__ volatile("csrw mtvec, %0" ::"r"(address));
  return IRQ_OK;
}

void irq_wait_for_interrupt(void) {
  __asm__ volatile("wfi" ::: "memory");
}
