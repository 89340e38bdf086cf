/* Driver of the platform interrupt controller and the host core's side of interrupts
   (docs/drivers.md). Controller registers come from generated/irq_controller_regs.h; the
   host core is RV32 M-mode: mie.MEIE is the controller's line, mstatus.MIE the global enable.

   The controller (docs/registers/irq_controller.md): a rising edge of source n latches
   PENDING[n]; the core's line is high while (PENDING & ENABLE) != 0; ACK[n] clears PENDING[n]
   once the device has dropped its line (clear the cause in the device first). There is no
   claim register: irq_claim picks the lowest-numbered pending enabled source in software.

   Two ways to use it:
   - interrupt handler: irq_set_trap_vector(vector), irq_enable_source, irq_external_enable,
     irq_global_enable; the vector's handler calls irq_claim / services / irq_ack;
   - polling with interrupts globally disabled: irq_global_disable, then irq_wait_for_interrupt
     (wfi) in a loop that checks the device. RISC-V wfi wakes on a pending enabled interrupt
     (mip & mie) even with mstatus.MIE = 0, and no trap is taken (simt_wait does this).

   C11, freestanding-friendly (no libc calls); the host-core functions are RISC-V only. */
#ifndef GRUG_IRQ_DRIVER_H
#define GRUG_IRQ_DRIVER_H

#include "generated/irq_controller_regs.h"

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Every source the controller has (bit n: source n; PLATFORM_IRQ_* in platform_map.h). */
#define IRQ_SOURCE_MASK                                                                            \
  (IRQ_CONTROLLER_REGS__ENABLE__SIMT_bm | IRQ_CONTROLLER_REGS__ENABLE__GRUG_bm)
#define IRQ_SOURCE_COUNT 2u
/* Reads of RAW irq_ack makes while the source's line is still high. */
#define IRQ_ACK_MAX_POLLS 64u
/* irq_claim's answer when no enabled source is pending. */
#define IRQ_NO_SOURCE 0xffffffffu

/* mie.MEIE and mstatus.MIE (RISC-V privileged spec). */
#define IRQ_MIE_MEIE (1u << 11)
#define IRQ_MSTATUS_MIE (1u << 3)
/* mcause of the machine external interrupt. */
#define IRQ_MCAUSE_MACHINE_EXTERNAL 0x8000000bu

typedef enum IrqStatus {
  IRQ_OK = 0,
  IRQ_ERR_ARGUMENT = 1,  /* a null pointer, a source the controller does not have, or a trap
                            vector not aligned to 4 */
  IRQ_ERR_LINE_HIGH = 2, /* irq_ack: the device still drives its line (its cause is not
                            cleared); ACK was written, the request stays pending */
} IrqStatus;

/* The interrupt controller. Initialise with irq_init; the field is the driver's. */
typedef struct IrqController {
  volatile irq_controller_regs_t* regs;
} IrqController;

/** Name of a status code ("IRQ_ERR_ARGUMENT"); "IRQ_ERR_?" for a value outside the enum. */
const char* irq_status_name(IrqStatus status);

/** Binds `ctrl` to the block at `base`, disables every source and acknowledges every pending
    request (a source whose line is still high stays pending, masked). */
IrqStatus irq_init(IrqController* ctrl, uintptr_t base);

/** Sets / clears ENABLE[source] (read-modify-write: call with interrupts globally disabled
    if a handler also changes ENABLE). IRQ_ERR_ARGUMENT for an unknown source. */
IrqStatus irq_enable_source(IrqController* ctrl, uint32_t source);
IrqStatus irq_disable_source(IrqController* ctrl, uint32_t source);
/** ENABLE[source]; false for an unknown source. */
bool irq_source_enabled(const IrqController* ctrl, uint32_t source);

/** ENABLE, PENDING and RAW (line levels) as source masks. */
uint32_t irq_enabled_mask(const IrqController* ctrl);
uint32_t irq_pending_mask(const IrqController* ctrl);
uint32_t irq_raw_mask(const IrqController* ctrl);

/** The lowest-numbered source that is pending and enabled (the one interrupting the core),
    or IRQ_NO_SOURCE. Changes nothing: acknowledge with irq_ack after servicing it. */
uint32_t irq_claim(const IrqController* ctrl);

/** Acknowledges `source` once its line is low: a device's line falls a moment after its cause
    is cleared, so RAW is read (at most IRQ_ACK_MAX_POLLS times) until it does, then ACK is
    written. IRQ_ERR_LINE_HIGH when the line stayed high (the request stays pending),
    IRQ_ERR_ARGUMENT for an unknown source. */
IrqStatus irq_ack(IrqController* ctrl, uint32_t source);

/* Host core (M-mode CSRs). */

/** mie.MEIE on / off: whether the controller's line can interrupt or wake the core. */
void irq_external_enable(void);
void irq_external_disable(void);
bool irq_external_enabled(void);

/** Sets mstatus.MIE: pending enabled interrupts are taken through mtvec. */
void irq_global_enable(void);
/** Clears mstatus.MIE and returns its previous value for irq_global_restore. */
uint32_t irq_global_disable(void);
/** Restores mstatus.MIE as irq_global_disable found it. */
void irq_global_restore(uint32_t previous);
/** Current mstatus.MIE. */
bool irq_global_enabled(void);

/** mtvec = vector in direct mode (every trap enters at `vector`); IRQ_ERR_ARGUMENT when it is
    null or not 4-byte aligned, and mtvec is left unchanged. */
IrqStatus irq_set_trap_vector(void (*vector)(void));

/** wfi: sleeps until an interrupt is pending and enabled in mie (whatever mstatus.MIE says);
    it may also return early. Callers re-check their condition after it. */
void irq_wait_for_interrupt(void);

#ifdef __cplusplus
}
#endif

#endif
