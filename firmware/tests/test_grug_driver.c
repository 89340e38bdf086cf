/* The GrUG driver on the platform's GrUG unit, through the host core's accelerator port:
   self-check, configuration (valid and refused), traversal against a hash table and group
   table in this program's memory, the error flags (range, NaN/infinity, bus error, invalid
   configuration), the interrupt through mtvec and the interrupt controller, W1C, counters and
   cache invalidation. Exits 0, or the number of the first failing check. */
#define CHECK_PROGRAM "test_grug_driver"
#include "check.h"
#include "generated/irq_controller_regs.h"
#include "grug_driver.h"
#include "grug_insn.h"
#include "grug_layout.h"
#include "platform_map.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GRID_LOG2 7u
#define GRID (1u << GRID_LOG2)
#define UNMAPPED_BASE 0x20000000u /* nothing is mapped there: the fetch gets a bus error */
#define IRQC ((volatile irq_controller_regs_t*)PLATFORM_IRQ_CONTROLLER_BASE)
#define MEIE (1u << 11)
#define MCAUSE_MACHINE_EXTERNAL 0x8000000bu
#define IRQ_WAIT_POLLS 100

#define CSR_READ(name)                                                                             \
  ({                                                                                               \
    uint32_t v_;                                                                                   \
    __asm__ volatile("csrr %0, " #name : "=r"(v_));                                                \
    v_;                                                                                            \
  })
#define CSR_WRITE(name, v) __asm__ volatile("csrw " #name ", %0" ::"r"((uint32_t)(v)))
#define CSR_SET(name, v) __asm__ volatile("csrs " #name ", %0" ::"r"((uint32_t)(v)))

/* One 2-byte entry per cell of the 128^3 grid (4 MiB, zeroed .bss: every cell -> group 0). */
static uint16_t hash_table[GRID * GRID * GRID] __attribute__((aligned(64)));
static GrugGroup groups[8];
static GrugDevice dev;

static volatile uint32_t irq_count, irq_flags, handler_calls, handler_flags;

static void record_error(void* context, uint32_t flags) {
  (void)context;
  ++handler_calls;
  handler_flags |= flags;
}

void grug_irq_vector(void);

/* Called by grug_irq_vector.S: claims the GrUG source, services and acknowledges it. */
void grug_test_trap(void) {
  const uint32_t cause = CSR_READ(mcause);
  if (cause != MCAUSE_MACHINE_EXTERNAL) {
    printf("test_grug_driver: unexpected trap, mcause 0x%08lx mepc 0x%08lx\n", (unsigned long)cause,
           (unsigned long)CSR_READ(mepc));
    exit(250);
  }
  if (IRQC->PENDING & IRQ_CONTROLLER_REGS__PENDING__GRUG_bm) {
    irq_flags |= grug_service_errors(&dev);
    ++irq_count;
    IRQC->ACK = IRQ_CONTROLLER_REGS__ACK__GRUG_bm;
  }
}

static uint32_t axis_cell(float p) {
  return (uint32_t)((p + 1.0f) * (0.5f * (float)GRID)); /* p inside (-1, 1) */
}

/* The cell the unit hashes o + t * d to (fused projection, as the unit computes it). */
static uint32_t cell_of(const float o[3], const float d[3], float t) {
  return axis_cell(grug_project(o[0], d[0], t)) << (2u * GRID_LOG2) |
         axis_cell(grug_project(o[1], d[1], t)) << GRID_LOG2 |
         axis_cell(grug_project(o[2], d[2], t));
}

static uint32_t trav(const float o[3], const float d[3], float t) {
  grug_set_origin(o[0], o[1], o[2]);
  grug_set_direction(d[0], d[1], d[2]);
  return grug_trav(t);
}

static uint32_t group_address(unsigned index) {
  return (uint32_t)(uintptr_t)&groups[index];
}

static int same_config(const GrugConfig* a, const GrugConfig* b) {
  return a->grid_log2 == b->grid_log2 && a->entry_bytes == b->entry_bytes &&
         a->hash_table_base == b->hash_table_base && a->group_table_base == b->group_table_base;
}

/* Polls (bounded) until `count` interrupts have been taken; the MMIO reads let the core see
   the interrupt line. */
static int wait_irqs(uint32_t count) {
  for (int i = 0; i < IRQ_WAIT_POLLS && irq_count < count; ++i)
    (void)grug_irq_pending(&dev);
  return irq_count == count;
}

static void check_refused(const GrugConfig* valid, GrugConfig bad, GrugStatus expected) {
  CHECK(grug_check_config(&bad) == expected);
  CHECK(grug_configure(&dev, &bad) == expected);
  GrugConfig now;
  CHECK(grug_read_config(&dev, &now) == GRUG_OK);
  CHECK(same_config(&now, valid));
  CHECK(grug_error_flags(&dev) == 0);
}

int main(void) {
  /* Init and self-check. */
  CHECK(grug_init(&dev, PLATFORM_GRUG_REGS_BASE) == GRUG_OK);
  CHECK(grug_self_check(&dev) == GRUG_OK);
  CHECK(!grug_is_enabled(&dev));
  CHECK(grug_error_flags(&dev) == 0);
  CHECK(grug_interrupts_enabled(&dev) == 0);
  CHECK(grug_init(NULL, PLATFORM_GRUG_REGS_BASE) == GRUG_ERR_ARGUMENT);
  CHECK(strcmp(grug_status_name(GRUG_ERR_TIMEOUT), "GRUG_ERR_TIMEOUT") == 0);
  CHECK(strcmp(grug_status_name((GrugStatus)99), "GRUG_ERR_?") == 0);
  GrugCacheInfo cache;
  CHECK(grug_cache_info(&dev, &cache) == GRUG_OK);
  CHECK(cache.ways > 0 && cache.line_bytes >= 4 &&
        (cache.line_bytes & (cache.line_bytes - 1)) == 0);
  CHECK(cache.size_bytes % (cache.ways * cache.line_bytes) == 0);

  /* A valid configuration. */
  const GrugConfig valid = {GRID_LOG2, 2, (uint32_t)(uintptr_t)hash_table, group_address(0),
                            GRUG_CELL_ORDER_XMAJOR};
  CHECK(grug_configure(&dev, &valid) == GRUG_OK);
  GrugConfig readback;
  CHECK(grug_read_config(&dev, &readback) == GRUG_OK);
  CHECK(same_config(&readback, &valid));

  /* Refused configurations leave the unit unchanged. */
  GrugConfig bad = valid;
  bad.grid_log2 = 6;
  check_refused(&valid, bad, GRUG_ERR_GRID_LOG2);
  bad.grid_log2 = 10;
  check_refused(&valid, bad, GRUG_ERR_GRID_LOG2);
  bad = valid;
  bad.entry_bytes = 3;
  check_refused(&valid, bad, GRUG_ERR_ENTRY_BYTES);
  bad.entry_bytes = 0;
  check_refused(&valid, bad, GRUG_ERR_ENTRY_BYTES);
  bad = valid;
  bad.hash_table_base = 0;
  check_refused(&valid, bad, GRUG_ERR_HASH_BASE);
  bad.hash_table_base = valid.hash_table_base + 1;
  check_refused(&valid, bad, GRUG_ERR_HASH_BASE);
  bad.entry_bytes = 4;
  bad.hash_table_base = valid.hash_table_base + 2;
  check_refused(&valid, bad, GRUG_ERR_HASH_BASE);
  bad.grid_log2 = 9; /* 512 MiB of entries from 0xF0000000 wrap past 4 GiB */
  bad.hash_table_base = 0xF0000000u;
  check_refused(&valid, bad, GRUG_ERR_HASH_BASE);
  bad = valid;
  bad.group_table_base = 0;
  check_refused(&valid, bad, GRUG_ERR_GROUP_BASE);
  bad.group_table_base = valid.group_table_base + 2;
  check_refused(&valid, bad, GRUG_ERR_GROUP_BASE);
  CHECK(grug_configure(&dev, NULL) == GRUG_ERR_ARGUMENT);

  /* Enable; configuring while enabled is refused without touching the registers. */
  CHECK(grug_enable(&dev) == GRUG_OK);
  CHECK(grug_is_enabled(&dev));
  CHECK(grug_enable(&dev) == GRUG_OK);
  GrugConfig other = valid;
  other.grid_log2 = 8;
  CHECK(grug_configure(&dev, &other) == GRUG_ERR_ENABLED);
  CHECK(grug_read_config(&dev, &readback) == GRUG_OK);
  CHECK(same_config(&readback, &valid));
  CHECK(grug_error_flags(&dev) == 0);

  /* In-range rays return the group their cell's entry names. */
  const float oa[3] = {0.25f, -0.375f, 0.5625f}, da[3] = {0.5f, 0.25f, -0.125f};
  const float ob[3] = {-0.7f, 0.1f, 0.3f}, db[3] = {0.0f, 0.0f, 1.0f};
  const uint32_t cell_a = cell_of(oa, da, 0.5f);
  CHECK(cell_a == (96u << 14 | 48u << 7 | 96u)); /* o + 0.5 d = (0.5, -0.25, 0.5) */
  CHECK(cell_a != cell_of(ob, db, 0.25f));
  hash_table[cell_a] = 5;
  CHECK(trav(oa, da, 0.5f) == group_address(5));
  CHECK(trav(ob, db, 0.25f) == group_address(0));
  CHECK(grug_error_flags(&dev) == 0);
  GrugCounters counters;
  CHECK(grug_read_counters(&dev, &counters) == GRUG_OK);
  CHECK(counters.requests == 2 && counters.rays == 2 && counters.errors == 0);
  CHECK(counters.cache_hits + counters.cache_misses == 2 && counters.cache_misses >= 1);

  /* The cache keeps the old entry until it is invalidated. */
  CHECK(trav(oa, da, 0.5f) == group_address(5)); /* a hit */
  hash_table[cell_a] = 3;
  CHECK(trav(oa, da, 0.5f) == group_address(5)); /* stale line */
  CHECK(grug_read_counters(&dev, &counters) == GRUG_OK);
  const uint32_t misses = counters.cache_misses;
  CHECK(counters.cache_hits == 2 + (2 - misses));
  CHECK(grug_cache_invalidate(&dev, GRUG_DEFAULT_MAX_POLLS) == GRUG_OK);
  CHECK(trav(oa, da, 0.5f) == group_address(3));
  CHECK(grug_read_counters(&dev, &counters) == GRUG_OK);
  CHECK(counters.cache_misses == misses + 1 && counters.requests == 5);
  CHECK(grug_wait_idle(&dev, 0) == GRUG_ERR_ARGUMENT);

  /* Counter clear. */
  CHECK(grug_clear_counters(&dev) == GRUG_OK);
  CHECK(grug_read_counters(&dev, &counters) == GRUG_OK);
  CHECK(counters.requests == 0 && counters.rays == 0 && counters.cache_hits == 0 &&
        counters.cache_misses == 0 && counters.stall_cycles == 0 && counters.errors == 0);

  /* Error flags without the interrupt: reported through the handler, cleared by W1C. */
  grug_set_error_handler(&dev, record_error, NULL);
  const float outside[3] = {3.0f, 0.0f, 0.0f}, zero[3] = {0.0f, 0.0f, 0.0f};
  CHECK(trav(outside, zero, 0.0f) == group_address(0)); /* clamped to the edge cell */
  CHECK(grug_error_flags(&dev) == GRUG_ERROR_RANGE);
  CHECK(!grug_irq_pending(&dev));
  CHECK(grug_service_errors(&dev) == GRUG_ERROR_RANGE);
  CHECK(handler_calls == 1 && handler_flags == GRUG_ERROR_RANGE);
  CHECK(grug_error_flags(&dev) == 0);
  CHECK(grug_service_errors(&dev) == 0 && handler_calls == 1);
  const float nan_origin[3] = {NAN, 0.0f, 0.0f}, x_axis[3] = {1.0f, 0.0f, 0.0f};
  CHECK(trav(nan_origin, x_axis, 0.0f) == GRUG_INSN_NO_GROUP);
  CHECK(trav(oa, x_axis, INFINITY) == GRUG_INSN_NO_GROUP);
  CHECK(grug_error_flags(&dev) == GRUG_ERROR_NAN_INF);
  CHECK(grug_clear_errors(&dev, GRUG_ERROR_ALL + 1) == GRUG_ERR_ARGUMENT);
  CHECK(grug_error_flags(&dev) == GRUG_ERROR_NAN_INF);
  CHECK(grug_clear_errors(&dev, GRUG_ERROR_NAN_INF) == GRUG_OK);
  CHECK(grug_error_flags(&dev) == 0 && handler_calls == 1);
  CHECK(grug_read_counters(&dev, &counters) == GRUG_OK);
  CHECK(counters.errors == 3 && counters.requests == 3 && counters.rays == 3);

  /* The interrupt: unit -> interrupt controller -> mip.MEIP -> mtvec. */
  CSR_WRITE(mtvec, (uint32_t)(uintptr_t)grug_irq_vector);
  IRQC->ENABLE = IRQ_CONTROLLER_REGS__ENABLE__GRUG_bm;
  CSR_SET(mie, MEIE);
  CSR_SET(mstatus, 8u); /* MIE */
  CHECK(grug_enable_interrupts(&dev, GRUG_ERROR_ALL + 1) == GRUG_ERR_ARGUMENT);
  CHECK(grug_interrupts_enabled(&dev) == 0);
  CHECK(grug_enable_interrupts(&dev, GRUG_ERROR_ALL) == GRUG_OK);
  CHECK(grug_interrupts_enabled(&dev) == GRUG_ERROR_ALL);
  CHECK(trav(outside, zero, 0.0f) == group_address(0));
  CHECK(wait_irqs(1));
  CHECK(irq_flags == GRUG_ERROR_RANGE && handler_calls == 2);
  CHECK(grug_error_flags(&dev) == 0 && !grug_irq_pending(&dev));
  CHECK((IRQC->PENDING & IRQ_CONTROLLER_REGS__PENDING__GRUG_bm) == 0);
  CHECK(trav(nan_origin, x_axis, 0.0f) == GRUG_INSN_NO_GROUP);
  CHECK(wait_irqs(2));
  CHECK(irq_flags == (GRUG_ERROR_RANGE | GRUG_ERROR_NAN_INF));
  /* A flag whose enable is off sets no interrupt. */
  CHECK(grug_enable_interrupts(&dev, GRUG_ERROR_NAN_INF | GRUG_ERROR_BUS_ERROR) == GRUG_OK);
  CHECK(trav(outside, zero, 0.0f) == group_address(0));
  CHECK(!wait_irqs(3) && irq_count == 2);
  CHECK(grug_error_flags(&dev) == GRUG_ERROR_RANGE && !grug_irq_pending(&dev));
  CHECK(grug_service_errors(&dev) == GRUG_ERROR_RANGE);

  /* The hash table at unmapped memory: the miss fetch gets a bus error. */
  CHECK(grug_disable(&dev) == GRUG_OK);
  CHECK(!grug_is_enabled(&dev));
  GrugConfig unmapped = valid;
  unmapped.hash_table_base = UNMAPPED_BASE;
  CHECK(grug_configure(&dev, &unmapped) == GRUG_OK);
  CHECK(grug_enable(&dev) == GRUG_OK);
  CHECK(grug_cache_invalidate(&dev, GRUG_DEFAULT_MAX_POLLS) == GRUG_OK);
  CHECK(grug_clear_counters(&dev) == GRUG_OK);
  CHECK(trav(oa, da, 0.5f) == GRUG_INSN_NO_GROUP);
  CHECK(wait_irqs(3));
  CHECK((irq_flags & GRUG_ERROR_BUS_ERROR) != 0 && grug_error_flags(&dev) == 0);
  CHECK(grug_read_counters(&dev, &counters) == GRUG_OK);
  CHECK(counters.cache_misses == 1 && counters.errors == 1);

  /* An invalid configuration written behind the driver's back: the unit refuses to enable. */
  CHECK(grug_disable(&dev) == GRUG_OK);
  dev.regs->CONFIG =
      (5u << GRUG_REGS__CONFIG__GRID_LOG2_bp) | (2u << GRUG_REGS__CONFIG__ENTRY_BYTES_bp);
  CHECK(grug_enable(&dev) == GRUG_ERR_REFUSED);
  CHECK(!grug_is_enabled(&dev));
  CHECK(grug_error_flags(&dev) == GRUG_ERROR_CONFIG_INVALID);
  CHECK(irq_count == 3); /* CONFIG_INVALID's interrupt is off */
  CHECK(grug_clear_errors(&dev, GRUG_ERROR_CONFIG_INVALID) == GRUG_OK);

  /* Soft reset keeps the configuration; a disabled unit answers no group and flags nothing. */
  CHECK(grug_configure(&dev, &valid) == GRUG_OK);
  CHECK(grug_enable(&dev) == GRUG_OK);
  CHECK(trav(oa, da, 0.5f) == group_address(3));
  CHECK(grug_soft_reset(&dev) == GRUG_OK);
  CHECK(!grug_is_enabled(&dev));
  CHECK(grug_read_config(&dev, &readback) == GRUG_OK && same_config(&readback, &valid));
  CHECK(grug_read_counters(&dev, &counters) == GRUG_OK && counters.requests == 0);
  CHECK(trav(oa, da, 0.5f) == GRUG_INSN_NO_GROUP);
  CHECK(grug_error_flags(&dev) == 0);
  return 0;
}
