/* Driver of the GrUG ray-traversal unit (docs/drivers.md). Every register offset and field
   comes from the generated header generated/grug_regs.h; nothing here repeats an address.

   Sequence of a host program:
       GrugDevice dev;
       grug_init(&dev, PLATFORM_GRUG_REGS_BASE);            // self-check + soft reset
       grug_configure(&dev, &config);                       // refused with a GrugStatus
       grug_set_error_handler(&dev, on_error, context);
       grug_enable_interrupts(&dev, GRUG_ERROR_ALL);
       grug_enable(&dev);
       ... kernels issue grug.trav ...
       grug_service_errors(&dev);                           // from the interrupt handler
       grug_read_counters(&dev, &counters);
       grug_disable(&dev);

   Every function takes a device set up by grug_init; those returning a GrugStatus check their
   pointers (GRUG_ERR_ARGUMENT), the others (flag and level reads) do not. No function blocks
   without a bound: waits poll STATUS at most `max_polls` times. C11,
   freestanding-friendly (no libc calls). */
#ifndef GRUG_DRIVER_H
#define GRUG_DRIVER_H

#include "generated/grug_regs.h"
#include "grug_layout.h" /* GRUG_CELL_ORDER_* */

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Register-map version this driver is written for (the generated header's reset values). */
#define GRUG_DRIVER_ID GRUG_REGS__ID__ID_reset
#define GRUG_DRIVER_VERSION_MAJOR GRUG_REGS__VERSION__MAJOR_reset
#define GRUG_DRIVER_VERSION_MINOR GRUG_REGS__VERSION__MINOR_reset

/* Valid configuration values (docs/registers/grug.md, CONFIG and CTRL.ENABLE). */
#define GRUG_GRID_LOG2_MIN 7u
#define GRUG_GRID_LOG2_MAX 9u
#define GRUG_GROUP_TABLE_ALIGN 4u

/* Sticky ERROR flags (same bit positions in INT_ENABLE). */
#define GRUG_ERROR_RANGE GRUG_REGS__ERROR__RANGE_bm
#define GRUG_ERROR_NAN_INF GRUG_REGS__ERROR__NAN_INF_bm
#define GRUG_ERROR_CONFIG_INVALID GRUG_REGS__ERROR__CONFIG_INVALID_bm
#define GRUG_ERROR_BUS_ERROR GRUG_REGS__ERROR__BUS_ERROR_bm
#define GRUG_ERROR_ALL                                                                             \
  (GRUG_ERROR_RANGE | GRUG_ERROR_NAN_INF | GRUG_ERROR_CONFIG_INVALID | GRUG_ERROR_BUS_ERROR)

/* Default bound of the STATUS.BUSY polls of grug_cache_invalidate and grug_wait_idle. */
#define GRUG_DEFAULT_MAX_POLLS 100000u

/* Result of every driver call that can fail. GRUG_OK is 0; the others are distinct, stable
   and documented in docs/drivers.md. */
typedef enum GrugStatus {
  GRUG_OK = 0,
  GRUG_ERR_ARGUMENT = 1,    /* a null pointer, or a mask with bits no ERROR flag has */
  GRUG_ERR_ID = 2,          /* ID register is not 'GRUG': no GrUG unit at this address */
  GRUG_ERR_VERSION = 3,     /* VERSION major differs, or minor is older than the driver's */
  GRUG_ERR_GRID_LOG2 = 4,   /* grid_log2 outside GRUG_GRID_LOG2_MIN..MAX */
  GRUG_ERR_ENTRY_BYTES = 5, /* entry_bytes neither 2 nor 4 */
  GRUG_ERR_HASH_BASE = 6,   /* hash table base 0, not aligned to entry_bytes, or the table
                               would wrap past the end of the 32-bit address space */
  GRUG_ERR_GROUP_BASE = 7,  /* group table base 0 or not aligned to GRUG_GROUP_TABLE_ALIGN */
  GRUG_ERR_ENABLED = 8,     /* configuration change while the unit is enabled */
  GRUG_ERR_REFUSED = 9,     /* the unit refused CTRL.ENABLE (it set ERROR.CONFIG_INVALID) */
  GRUG_ERR_TIMEOUT = 10,    /* STATUS.BUSY still set after the allowed number of polls */
  GRUG_ERR_CELL_ORDER = 11, /* cell_order neither GRUG_CELL_ORDER_XMAJOR nor _MORTON */
} GrugStatus;

/* Called by grug_service_errors with the ERROR flags that were set (before they are cleared). */
typedef void (*GrugErrorHandler)(void* context, uint32_t flags);

/* One GrUG unit. Initialise with grug_init; the fields are the driver's. */
typedef struct GrugDevice {
  volatile grug_regs_t* regs;
  GrugErrorHandler on_error;
  void* on_error_context;
} GrugDevice;

/* Scene-dependent configuration (the boot descriptor's grug fields). */
typedef struct GrugConfig {
  uint32_t grid_log2;        /* 7 (128^3), 8 (256^3) or 9 (512^3) */
  uint32_t entry_bytes;      /* hash-table entry size: 2 or 4 */
  uint32_t hash_table_base;  /* byte address, aligned to entry_bytes, non-zero */
  uint32_t group_table_base; /* byte address, aligned to 4, non-zero */
  uint32_t cell_order;       /* GRUG_CELL_ORDER_XMAJOR (0, the paper's) or GRUG_CELL_ORDER_MORTON:
                                how the hash table is indexed (CONFIG.CELL_ORDER) */
} GrugConfig;

/* The performance counters (32 bits, wrapping). */
typedef struct GrugCounters {
  uint32_t requests;
  uint32_t rays;
  uint32_t cache_hits;
  uint32_t cache_misses;
  uint32_t stall_cycles;
  uint32_t errors;
} GrugCounters;

/* Read-only geometry of the hash-table cache. */
typedef struct GrugCacheInfo {
  uint32_t size_bytes;
  uint32_t ways;
  uint32_t line_bytes;
} GrugCacheInfo;

/** Name of a status code ("GRUG_ERR_TIMEOUT"); "GRUG_ERR_?" for a value outside the enum. */
const char* grug_status_name(GrugStatus status);

/** Binds `dev` to the register block at `base`, self-checks it and soft-resets the unit
    (disabled, ERROR, counters and cache cleared, INT_ENABLE 0). On an ID or version mismatch
    returns that error and writes nothing to the block. */
GrugStatus grug_init(GrugDevice* dev, uintptr_t base);

/** Reads ID and VERSION: GRUG_ERR_ID unless ID is GRUG_DRIVER_ID, GRUG_ERR_VERSION unless the
    major equals GRUG_DRIVER_VERSION_MAJOR and the minor is at least GRUG_DRIVER_VERSION_MINOR. */
GrugStatus grug_self_check(const GrugDevice* dev);

/** Pure check of `config` (no register access): the first failing rule's error, or GRUG_OK. */
GrugStatus grug_check_config(const GrugConfig* config);

/** Writes CONFIG and both table bases. Refuses (GRUG_ERR_ENABLED, or grug_check_config's error)
    without writing any register, so a refused call leaves the unit unchanged. */
GrugStatus grug_configure(GrugDevice* dev, const GrugConfig* config);

/** Reads the configuration registers back into `config`. */
GrugStatus grug_read_config(const GrugDevice* dev, GrugConfig* config);

/** Sets CTRL.ENABLE and reads STATUS.ENABLED back: GRUG_ERR_REFUSED when the unit refused it
    (its configuration registers are invalid; ERROR.CONFIG_INVALID is then set). Idempotent. */
GrugStatus grug_enable(GrugDevice* dev);

/** Clears CTRL.ENABLE: later grug.trav lanes get GRUG_INSN_NO_GROUP. */
GrugStatus grug_disable(GrugDevice* dev);

/** True while STATUS.ENABLED is set. */
bool grug_is_enabled(const GrugDevice* dev);

/** Soft reset (CTRL.SOFT_RESET): aborts requests, clears ENABLE, ERROR, counters and cache;
    keeps the configuration and INT_ENABLE. */
GrugStatus grug_soft_reset(GrugDevice* dev);

/** The sticky ERROR flags (GRUG_ERROR_*), not cleared. */
uint32_t grug_error_flags(const GrugDevice* dev);

/** Clears the ERROR flags in `flags` (write-1-to-clear); GRUG_ERR_ARGUMENT for unknown bits. */
GrugStatus grug_clear_errors(GrugDevice* dev, uint32_t flags);

/** Handler grug_service_errors reports to (NULL: none). */
void grug_set_error_handler(GrugDevice* dev, GrugErrorHandler handler, void* context);

/** Reads ERROR; if any flag is set calls the handler with them and clears exactly those flags
    (the unit's interrupt line drops unless a new flag arrived meanwhile). Returns the flags. */
uint32_t grug_service_errors(GrugDevice* dev);

/** Sets INT_ENABLE to `flags` (0 disables the interrupt); GRUG_ERR_ARGUMENT for unknown bits. */
GrugStatus grug_enable_interrupts(GrugDevice* dev, uint32_t flags);

/** Current INT_ENABLE. */
uint32_t grug_interrupts_enabled(const GrugDevice* dev);

/** Level of the unit's interrupt line (STATUS.IRQ: ERROR & INT_ENABLE != 0). */
bool grug_irq_pending(const GrugDevice* dev);

/** Reads every performance counter into `counters`. */
GrugStatus grug_read_counters(const GrugDevice* dev, GrugCounters* counters);

/** Zeroes every performance counter (PERF_CTRL.CLEAR). */
GrugStatus grug_clear_counters(GrugDevice* dev);

/** Polls STATUS.BUSY until it reads 0, at most `max_polls` reads (>= 1): GRUG_ERR_TIMEOUT if
    the unit is still busy after them, GRUG_ERR_ARGUMENT for max_polls 0. */
GrugStatus grug_wait_idle(const GrugDevice* dev, uint32_t max_polls);

/** Waits for the unit to be idle (as grug_wait_idle) and invalidates every hash-table cache
    line; after a timeout the cache is left untouched. Call after changing the tables. */
GrugStatus grug_cache_invalidate(GrugDevice* dev, uint32_t max_polls);

/** Reads the cache geometry registers. */
GrugStatus grug_cache_info(const GrugDevice* dev, GrugCacheInfo* info);

#ifdef __cplusplus
}
#endif

#endif
