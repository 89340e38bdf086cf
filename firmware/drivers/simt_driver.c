/* SIMT launch driver (simt_driver.h). Registers are reached only through the generated
   simt_regs_t layout and field macros, one aligned 32-bit volatile access each. */
#include "simt_driver.h"

#include <stddef.h>

#define FIELD(value, reg, field)                                                                   \
  (((value)&SIMT_REGS__##reg##__##field##_bm) >> SIMT_REGS__##reg##__##field##_bp)
#define MAKE_FIELD(value, reg, field)                                                              \
  (((uint32_t)(value) << SIMT_REGS__##reg##__##field##_bp) & SIMT_REGS__##reg##__##field##_bm)

_Static_assert(SIMT_REGS__IRQ_ENABLE__DONE_bm == SIMT_EVENT_DONE &&
                   SIMT_REGS__IRQ_ENABLE__FAULT_bm == SIMT_EVENT_FAULT,
               "IRQ_ENABLE and IRQ_STATUS share their bits");

static inline uint32_t mmio_read(const volatile uint32_t* reg) {
  return *reg;
}

static inline void mmio_write(volatile uint32_t* reg, uint32_t value) {
  *reg = value;
}

static inline bool bound(const SimtDevice* dev) {
  return dev != NULL && dev->regs != NULL;
}

const char* simt_status_name(SimtStatus status) {
  switch (status) {
  case SIMT_OK:
    return "SIMT_OK";
  case SIMT_ERR_ARGUMENT:
    return "SIMT_ERR_ARGUMENT";
  case SIMT_ERR_ID:
    return "SIMT_ERR_ID";
  case SIMT_ERR_VERSION:
    return "SIMT_ERR_VERSION";
  case SIMT_ERR_GEOMETRY:
    return "SIMT_ERR_GEOMETRY";
  case SIMT_ERR_ENTRY:
    return "SIMT_ERR_ENTRY";
  case SIMT_ERR_THREADS:
    return "SIMT_ERR_THREADS";
  case SIMT_ERR_BUSY:
    return "SIMT_ERR_BUSY";
  case SIMT_ERR_IDLE:
    return "SIMT_ERR_IDLE";
  case SIMT_ERR_FAULT:
    return "SIMT_ERR_FAULT";
  case SIMT_ERR_ABORTED:
    return "SIMT_ERR_ABORTED";
  case SIMT_ERR_TIMEOUT:
    return "SIMT_ERR_TIMEOUT";
  }
  return "SIMT_ERR_?";
}

const char* simt_fault_cause_name(SimtFaultCause cause) {
  switch (cause) {
  case SIMT_FAULT_NONE:
    return "NONE";
  case SIMT_FAULT_ILLEGAL_INSTRUCTION:
    return "ILLEGAL_INSTRUCTION";
  case SIMT_FAULT_MISALIGNED:
    return "MISALIGNED";
  case SIMT_FAULT_ACCESS_FAULT:
    return "ACCESS_FAULT";
  case SIMT_FAULT_BUS_ERROR:
    return "BUS_ERROR";
  case SIMT_FAULT_LIMIT:
    return "LIMIT";
  case SIMT_FAULT_ECALL:
    return "ECALL";
  }
  return "?";
}

/* A variable, not the macro: with minor version 0 the comparison below would be constant. */
static const uint32_t EXPECTED_MINOR = SIMT_DRIVER_VERSION_MINOR;

SimtStatus simt_self_check(const SimtDevice* dev) {
  if (!bound(dev))
    return SIMT_ERR_ARGUMENT;
  if (FIELD(mmio_read(&dev->regs->ID), ID, ID) != SIMT_DRIVER_ID)
    return SIMT_ERR_ID;
  const uint32_t version = mmio_read(&dev->regs->VERSION);
  if (FIELD(version, VERSION, MAJOR) != SIMT_DRIVER_VERSION_MAJOR ||
      FIELD(version, VERSION, MINOR) < EXPECTED_MINOR)
    return SIMT_ERR_VERSION;
  return SIMT_OK;
}

SimtStatus simt_init(SimtDevice* dev, uintptr_t base) {
  if (dev == NULL || base == 0)
    return SIMT_ERR_ARGUMENT;
  dev->regs = (volatile simt_regs_t*)base;
  dev->irqc = NULL;
  dev->irq_source = 0;
  dev->running = false;
  dev->polls = 0;
  const SimtStatus status = simt_self_check(dev);
  if (status != SIMT_OK)
    return status;
  SimtGeometry* g = &dev->geometry;
  g->cores = FIELD(mmio_read(&dev->regs->NUM_CORES), NUM_CORES, CORES);
  g->warps_per_core = FIELD(mmio_read(&dev->regs->NUM_WARPS), NUM_WARPS, WARPS);
  g->warp_size = FIELD(mmio_read(&dev->regs->WARP_SIZE), WARP_SIZE, THREADS);
  g->lanes = FIELD(mmio_read(&dev->regs->NUM_LANES), NUM_LANES, LANES);
  if (g->cores == 0 || g->warps_per_core == 0 || g->warp_size == 0 || g->lanes == 0 ||
      g->warp_size > SIMT_MAX_WARP_SIZE)
    return SIMT_ERR_GEOMETRY;
  if (simt_busy(dev))
    return SIMT_ERR_BUSY;
  mmio_write(&dev->regs->IRQ_ENABLE, 0);
  mmio_write(&dev->regs->IRQ_STATUS, SIMT_EVENT_ALL);
  return SIMT_OK;
}

uint32_t simt_thread_slots(const SimtDevice* dev) {
  return dev->geometry.cores * dev->geometry.warps_per_core * dev->geometry.warp_size;
}

SimtStatus simt_attach_irq(SimtDevice* dev, IrqController* ctrl, uint32_t source) {
  if (!bound(dev) || ctrl == NULL || ctrl->regs == NULL || source >= IRQ_SOURCE_COUNT)
    return SIMT_ERR_ARGUMENT;
  dev->irqc = ctrl;
  dev->irq_source = source;
  mmio_write(&dev->regs->IRQ_ENABLE, SIMT_EVENT_ALL);
  irq_disable_source(ctrl, source); /* enabled by simt_wait only, with mstatus.MIE clear */
  irq_external_enable();
  return SIMT_OK;
}

SimtStatus simt_enable_irq(SimtDevice* dev, uint32_t events) {
  if (!bound(dev) || (events & ~(uint32_t)SIMT_EVENT_ALL) != 0)
    return SIMT_ERR_ARGUMENT;
  mmio_write(&dev->regs->IRQ_ENABLE, events);
  return SIMT_OK;
}

uint32_t simt_irq_enabled(const SimtDevice* dev) {
  return mmio_read(&dev->regs->IRQ_ENABLE) & SIMT_EVENT_ALL;
}

uint32_t simt_irq_status(const SimtDevice* dev) {
  return mmio_read(&dev->regs->IRQ_STATUS) & SIMT_EVENT_ALL;
}

SimtStatus simt_clear_irq(SimtDevice* dev, uint32_t events) {
  if (!bound(dev) || (events & ~(uint32_t)SIMT_EVENT_ALL) != 0)
    return SIMT_ERR_ARGUMENT;
  if (events != 0)
    mmio_write(&dev->regs->IRQ_STATUS, events);
  /* The device's line falls (unless another enabled event is still set); irq_ack waits for
     that before it lets the controller's latched request go. */
  if (dev->irqc != NULL)
    (void)irq_ack(dev->irqc, dev->irq_source);
  return SIMT_OK;
}

bool simt_irq_ready(const SimtDevice* dev) {
  return bound(dev) && dev->irqc != NULL && simt_irq_enabled(dev) == SIMT_EVENT_ALL &&
         irq_external_enabled();
}

bool simt_busy(const SimtDevice* dev) {
  return FIELD(mmio_read(&dev->regs->STATUS), STATUS, BUSY) != 0;
}

SimtStatus simt_launch(SimtDevice* dev, uint32_t entry_pc, uint32_t arg_ptr,
                       uint32_t thread_count) {
  if (!bound(dev))
    return SIMT_ERR_ARGUMENT;
  if (entry_pc == 0 || entry_pc % SIMT_ENTRY_ALIGN != 0)
    return SIMT_ERR_ENTRY;
  if (thread_count == 0)
    return SIMT_ERR_THREADS;
  if (dev->running || simt_busy(dev))
    return SIMT_ERR_BUSY;
  simt_clear_irq(dev, SIMT_EVENT_ALL);
  mmio_write(&dev->regs->ENTRY_PC, MAKE_FIELD(entry_pc, ENTRY_PC, PC));
  mmio_write(&dev->regs->ARG_PTR, MAKE_FIELD(arg_ptr, ARG_PTR, PTR));
  mmio_write(&dev->regs->THREAD_COUNT, MAKE_FIELD(thread_count, THREAD_COUNT, COUNT));
  dev->running = true;
  mmio_write(&dev->regs->CTRL, MAKE_FIELD(1u, CTRL, START));
  return SIMT_OK;
}

SimtStatus simt_read_fault(const SimtDevice* dev, SimtFault* fault) {
  if (!bound(dev) || fault == NULL)
    return SIMT_ERR_ARGUMENT;
  const uint32_t info = mmio_read(&dev->regs->FAULT_INFO);
  fault->cause = (SimtFaultCause)FIELD(info, FAULT_INFO, CAUSE);
  fault->core = FIELD(info, FAULT_INFO, CORE);
  fault->warp = FIELD(info, FAULT_INFO, WARP);
  fault->lane = FIELD(info, FAULT_INFO, LANE);
  fault->pc = FIELD(mmio_read(&dev->regs->FAULT_PC), FAULT_PC, PC);
  return SIMT_OK;
}

SimtStatus simt_poll(SimtDevice* dev, SimtFault* fault) {
  if (!bound(dev))
    return SIMT_ERR_ARGUMENT;
  if (!dev->running)
    return SIMT_ERR_IDLE;
  const uint32_t status = mmio_read(&dev->regs->STATUS);
  if (FIELD(status, STATUS, BUSY))
    return SIMT_ERR_BUSY;
  dev->running = false;
  SimtStatus result = SIMT_ERR_ABORTED;
  if (FIELD(status, STATUS, FAULT)) {
    if (fault != NULL)
      simt_read_fault(dev, fault);
    result = SIMT_ERR_FAULT;
  } else if (FIELD(status, STATUS, DONE)) {
    result = SIMT_OK;
  }
  simt_clear_irq(dev, SIMT_EVENT_ALL);
  return result;
}

/* With mstatus.MIE set by the caller, lets the handlers of other pending sources run for one
   instruction; the SIMT source is masked meanwhile, so the completion stays the driver's
   (its PENDING bit is latched regardless of ENABLE). */
static void service_other_sources(SimtDevice* dev) {
  IrqController* ctrl = dev->irqc;
  const uint32_t own = 1u << dev->irq_source;
  if ((irq_pending_mask(ctrl) & irq_enabled_mask(ctrl) & ~own) == 0)
    return;
  irq_disable_source(ctrl, dev->irq_source);
  irq_global_enable();
  __asm__ volatile("nop" ::: "memory");
  irq_global_disable();
  irq_enable_source(ctrl, dev->irq_source);
}

SimtStatus simt_wait(SimtDevice* dev, SimtFault* fault, uint32_t max_waits) {
  if (!bound(dev) || max_waits == 0)
    return SIMT_ERR_ARGUMENT;
  dev->polls = 0;
  if (!dev->running)
    return SIMT_ERR_IDLE;
  /* Interrupts off between the STATUS read and wfi: a completion arriving in between stays
     pending in mip and wfi returns at once instead of the wake being lost to a handler. */
  const uint32_t mie = irq_global_disable();
  /* The SIMT source is the driver's, enabled only here (a request latched since the launch
     raises the line at once). */
  if (dev->irqc != NULL)
    irq_enable_source(dev->irqc, dev->irq_source);
  SimtStatus status = SIMT_ERR_BUSY;
  while (dev->polls < max_waits) {
    ++dev->polls;
    status = simt_poll(dev, fault);
    if (status != SIMT_ERR_BUSY)
      break;
    if (dev->polls == max_waits)
      break;
    if (simt_irq_ready(dev)) {
      irq_wait_for_interrupt();
      if (mie)
        service_other_sources(dev);
    }
  }
  if (dev->irqc != NULL)
    irq_disable_source(dev->irqc, dev->irq_source);
  irq_global_restore(mie);
  return status == SIMT_ERR_BUSY ? SIMT_ERR_TIMEOUT : status;
}
