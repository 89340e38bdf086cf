/* Driver of the SIMT cluster's launch registers (docs/drivers.md, docs/simt.md). Every
   register offset and field comes from the generated header generated/simt_regs.h.

   Sequence of a host program:
       IrqController irqc;
       irq_init(&irqc, PLATFORM_IRQ_CONTROLLER_BASE);
       SimtDevice dev;
       simt_init(&dev, PLATFORM_SIMT_CONTROL_BASE);          // self-check, geometry
       simt_attach_irq(&dev, &irqc, PLATFORM_IRQ_SIMT);      // completion wakes wfi
       simt_launch(&dev, (uint32_t)(uintptr_t)k_entry, (uint32_t)(uintptr_t)&args, n);
       SimtFault fault;
       SimtStatus s = simt_wait(&dev, &fault, SIMT_DEFAULT_MAX_WAITS);   // OK or the fault

   The completion is the driver's, never a trap handler's: the controller's SIMT source is
   enabled only inside simt_wait, which runs with mstatus.MIE cleared, sleeps in wfi (RISC-V
   wfi wakes on a pending enabled interrupt whatever mstatus.MIE says) and re-reads STATUS
   after every wake. It sleeps only while the wake path is enabled (IRQ_ENABLE DONE and
   FAULT, mie.MEIE); with either masked it polls STATUS instead. Either way it gives up after
   `max_waits` STATUS reads with SIMT_ERR_TIMEOUT, the kernel still running. C11,
   freestanding (no libc calls). */
#ifndef GRUG_SIMT_DRIVER_H
#define GRUG_SIMT_DRIVER_H

#include "generated/simt_regs.h"
#include "irq_driver.h"

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Register-map version this driver is written for (the generated header's reset values). */
#define SIMT_DRIVER_ID SIMT_REGS__ID__ID_reset
#define SIMT_DRIVER_VERSION_MAJOR SIMT_REGS__VERSION__MAJOR_reset
#define SIMT_DRIVER_VERSION_MINOR SIMT_REGS__VERSION__MINOR_reset

/* Completion events (IRQ_ENABLE and IRQ_STATUS bits). */
#define SIMT_EVENT_DONE SIMT_REGS__IRQ_STATUS__DONE_bm
#define SIMT_EVENT_FAULT SIMT_REGS__IRQ_STATUS__FAULT_bm
#define SIMT_EVENT_ALL (SIMT_EVENT_DONE | SIMT_EVENT_FAULT)

/* ENTRY_PC alignment and the largest warp the identity CSRs' masks can describe. */
#define SIMT_ENTRY_ALIGN 4u
#define SIMT_MAX_WARP_SIZE 32u

/* Default bound of simt_wait: STATUS reads (with the interrupt: wakes). */
#define SIMT_DEFAULT_MAX_WAITS 1000000u

/* Result of every driver call that can fail. SIMT_OK is 0; the others are distinct, stable
   and documented in docs/drivers.md. */
typedef enum SimtStatus {
  SIMT_OK = 0,
  SIMT_ERR_ARGUMENT = 1, /* a null pointer, max_waits 0, an unknown event bit or irq source */
  SIMT_ERR_ID = 2,       /* ID register is not 'SIMT': no SIMT cluster at this address */
  SIMT_ERR_VERSION = 3,  /* VERSION major differs, or minor is older than the driver's */
  SIMT_ERR_GEOMETRY = 4, /* a geometry register is 0, or WARP_SIZE exceeds 32 */
  SIMT_ERR_ENTRY = 5,    /* entry_pc is 0 or not 4-byte aligned */
  SIMT_ERR_THREADS = 6,  /* thread_count is 0 */
  SIMT_ERR_BUSY = 7,     /* a kernel is running, or the last launch was not yet collected
                            by simt_poll / simt_wait */
  SIMT_ERR_IDLE = 8,     /* simt_poll / simt_wait with no launch to collect */
  SIMT_ERR_FAULT = 9,    /* the kernel stopped with a fault; the SimtFault describes it */
  SIMT_ERR_ABORTED = 10, /* the kernel stopped with neither DONE nor FAULT (device reset) */
  SIMT_ERR_TIMEOUT = 11, /* still busy after max_waits STATUS reads */
} SimtStatus;

/* FAULT_INFO.CAUSE (models/simt/simt_regs.rdl, enum fault_cause_e; the C header generator
   drops enums, tests/drivers/test_simt_driver.cpp checks these against the model's). */
typedef enum SimtFaultCause {
  SIMT_FAULT_NONE = 0,
  SIMT_FAULT_ILLEGAL_INSTRUCTION = 1,
  SIMT_FAULT_MISALIGNED = 2,
  SIMT_FAULT_ACCESS_FAULT = 3, /* unmapped address */
  SIMT_FAULT_BUS_ERROR = 4,
  SIMT_FAULT_LIMIT = 5, /* simt.max_instructions reached */
  SIMT_FAULT_ECALL = 6, /* ecall or ebreak */
} SimtFaultCause;

/* Where and why a kernel stopped (FAULT_INFO, FAULT_PC). */
typedef struct SimtFault {
  SimtFaultCause cause;
  uint32_t core;
  uint32_t warp; /* within its core */
  uint32_t lane; /* within its warp */
  uint32_t pc;   /* the faulting instruction */
} SimtFault;

/* Read-only geometry registers. */
typedef struct SimtGeometry {
  uint32_t cores;
  uint32_t warps_per_core;
  uint32_t warp_size; /* threads per warp */
  uint32_t lanes;     /* execution lanes per core */
} SimtGeometry;

/* One SIMT cluster. Initialise with simt_init; the fields are the driver's. */
typedef struct SimtDevice {
  volatile simt_regs_t* regs;
  SimtGeometry geometry;
  IrqController* irqc; /* NULL: no interrupt, simt_wait polls */
  uint32_t irq_source;
  bool running;   /* launched and not yet collected */
  uint32_t polls; /* STATUS reads of the last simt_wait (a diagnostic) */
} SimtDevice;

/** Name of a status code ("SIMT_ERR_TIMEOUT"); "SIMT_ERR_?" for a value outside the enum. */
const char* simt_status_name(SimtStatus status);
/** Name of a fault cause ("ILLEGAL_INSTRUCTION"); "?" for a value outside the enum. */
const char* simt_fault_cause_name(SimtFaultCause cause);

/** Binds `dev` to the block at `base`, self-checks it, reads the geometry, and clears
    IRQ_ENABLE and IRQ_STATUS. On an ID, version or geometry error, or a kernel already
    running (SIMT_ERR_BUSY), returns that error and writes nothing to the block. */
SimtStatus simt_init(SimtDevice* dev, uintptr_t base);

/** Reads ID and VERSION: SIMT_ERR_ID unless ID is SIMT_DRIVER_ID, SIMT_ERR_VERSION unless the
    major equals SIMT_DRIVER_VERSION_MAJOR and the minor is at least SIMT_DRIVER_VERSION_MINOR. */
SimtStatus simt_self_check(const SimtDevice* dev);

/** Total hardware thread slots (cores x warps per core x warp size). */
uint32_t simt_thread_slots(const SimtDevice* dev);

/** Routes the completion interrupt through `ctrl` source `source`: IRQ_ENABLE = DONE | FAULT,
    mie.MEIE set, the controller source disabled (simt_wait enables it while it waits);
    mstatus.MIE is left alone. */
SimtStatus simt_attach_irq(SimtDevice* dev, IrqController* ctrl, uint32_t source);

/** Sets IRQ_ENABLE to `events` (SIMT_EVENT_*; 0 masks the line); SIMT_ERR_ARGUMENT for
    unknown bits. */
SimtStatus simt_enable_irq(SimtDevice* dev, uint32_t events);
/** Current IRQ_ENABLE. */
uint32_t simt_irq_enabled(const SimtDevice* dev);
/** The sticky IRQ_STATUS events, not cleared. */
uint32_t simt_irq_status(const SimtDevice* dev);
/** Clears the IRQ_STATUS events in `events` (write-1-to-clear), then acknowledges the
    controller source if one is attached; SIMT_ERR_ARGUMENT for unknown bits. */
SimtStatus simt_clear_irq(SimtDevice* dev, uint32_t events);
/** True when simt_wait can sleep: a controller is attached, IRQ_ENABLE has DONE and FAULT,
    and mie.MEIE is set. */
bool simt_irq_ready(const SimtDevice* dev);

/** Starts `thread_count` threads at `entry_pc` with a0 = `arg_ptr`. Refuses without writing a
    register: SIMT_ERR_ENTRY (0 or misaligned), SIMT_ERR_THREADS (0), SIMT_ERR_BUSY (a kernel
    runs, or the last one was not collected). Clears stale completion events first. */
SimtStatus simt_launch(SimtDevice* dev, uint32_t entry_pc, uint32_t arg_ptr, uint32_t thread_count);

/** STATUS.BUSY. */
bool simt_busy(const SimtDevice* dev);

/** One look at the launch, never waiting: SIMT_ERR_BUSY while it runs, SIMT_ERR_IDLE with
    none in flight; otherwise collects it (events cleared, controller acknowledged) and
    returns SIMT_OK, SIMT_ERR_FAULT (with `fault` filled when non-null) or SIMT_ERR_ABORTED. */
SimtStatus simt_poll(SimtDevice* dev, SimtFault* fault);

/** Waits for the launch to end, as simt_poll after each of at most `max_waits` STATUS reads;
    between reads sleeps in wfi when simt_irq_ready, else reads again at once. mstatus.MIE is
    cleared meanwhile and restored on return; while it was set, other pending sources are
    serviced by their handler between wakes (the SIMT source masked for that moment).
    SIMT_ERR_TIMEOUT when the kernel still runs after them (it goes on: wait again). The
    controller's SIMT source is enabled on entry and disabled on return. */
SimtStatus simt_wait(SimtDevice* dev, SimtFault* fault, uint32_t max_waits);

/** Reads FAULT_INFO and FAULT_PC (meaningful while STATUS.FAULT is set). */
SimtStatus simt_read_fault(const SimtDevice* dev, SimtFault* fault);

#ifdef __cplusplus
}
#endif

#endif
