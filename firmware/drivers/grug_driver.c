/* GrUG unit driver (grug_driver.h). Registers are reached only through the generated
   grug_regs_t layout and field macros, one aligned 32-bit volatile access each. */
#include "grug_driver.h"

#include <stddef.h>

#define FIELD(value, reg, field)                                                                   \
  (((value)&GRUG_REGS__##reg##__##field##_bm) >> GRUG_REGS__##reg##__##field##_bp)
#define MAKE_FIELD(value, reg, field)                                                              \
  (((uint32_t)(value) << GRUG_REGS__##reg##__##field##_bp) & GRUG_REGS__##reg##__##field##_bm)

static inline uint32_t mmio_read(const volatile uint32_t* reg) {
  return *reg;
}

static inline void mmio_write(volatile uint32_t* reg, uint32_t value) {
  *reg = value;
}

const char* grug_status_name(GrugStatus status) {
  switch (status) {
  case GRUG_OK:
    return "GRUG_OK";
  case GRUG_ERR_ARGUMENT:
    return "GRUG_ERR_ARGUMENT";
  case GRUG_ERR_ID:
    return "GRUG_ERR_ID";
  case GRUG_ERR_VERSION:
    return "GRUG_ERR_VERSION";
  case GRUG_ERR_GRID_LOG2:
    return "GRUG_ERR_GRID_LOG2";
  case GRUG_ERR_ENTRY_BYTES:
    return "GRUG_ERR_ENTRY_BYTES";
  case GRUG_ERR_HASH_BASE:
    return "GRUG_ERR_HASH_BASE";
  case GRUG_ERR_GROUP_BASE:
    return "GRUG_ERR_GROUP_BASE";
  case GRUG_ERR_ENABLED:
    return "GRUG_ERR_ENABLED";
  case GRUG_ERR_REFUSED:
    return "GRUG_ERR_REFUSED";
  case GRUG_ERR_TIMEOUT:
    return "GRUG_ERR_TIMEOUT";
  case GRUG_ERR_CELL_ORDER:
    return "GRUG_ERR_CELL_ORDER";
  }
  return "GRUG_ERR_?";
}

/* A variable, not the macro: with minor version 0 the comparison below would be constant. */
static const uint32_t EXPECTED_MINOR = GRUG_DRIVER_VERSION_MINOR;

GrugStatus grug_self_check(const GrugDevice* dev) {
  if (dev == NULL || dev->regs == NULL)
    return GRUG_ERR_ARGUMENT;
  if (FIELD(mmio_read(&dev->regs->ID), ID, ID) != GRUG_DRIVER_ID)
    return GRUG_ERR_ID;
  const uint32_t version = mmio_read(&dev->regs->VERSION);
  if (FIELD(version, VERSION, MAJOR) != GRUG_DRIVER_VERSION_MAJOR ||
      FIELD(version, VERSION, MINOR) < EXPECTED_MINOR)
    return GRUG_ERR_VERSION;
  return GRUG_OK;
}

GrugStatus grug_init(GrugDevice* dev, uintptr_t base) {
  if (dev == NULL || base == 0)
    return GRUG_ERR_ARGUMENT;
  dev->regs = (volatile grug_regs_t*)base;
  dev->on_error = NULL;
  dev->on_error_context = NULL;
  const GrugStatus status = grug_self_check(dev);
  if (status != GRUG_OK)
    return status;
  mmio_write(&dev->regs->INT_ENABLE, 0);
  return grug_soft_reset(dev);
}

GrugStatus grug_check_config(const GrugConfig* config) {
  if (config == NULL)
    return GRUG_ERR_ARGUMENT;
  if (config->grid_log2 < GRUG_GRID_LOG2_MIN || config->grid_log2 > GRUG_GRID_LOG2_MAX)
    return GRUG_ERR_GRID_LOG2;
  if (config->entry_bytes != 2 && config->entry_bytes != 4)
    return GRUG_ERR_ENTRY_BYTES;
  /* One entry per cell: 2^(3 * grid_log2) entries; 64-bit arithmetic cannot overflow here. */
  const uint64_t table_bytes = (UINT64_C(1) << (3u * config->grid_log2)) * config->entry_bytes;
  if (config->hash_table_base == 0 || config->hash_table_base % config->entry_bytes != 0 ||
      (uint64_t)config->hash_table_base + table_bytes > (UINT64_C(1) << 32))
    return GRUG_ERR_HASH_BASE;
  if (config->group_table_base == 0 || config->group_table_base % GRUG_GROUP_TABLE_ALIGN != 0)
    return GRUG_ERR_GROUP_BASE;
  if (config->cell_order != GRUG_CELL_ORDER_XMAJOR && config->cell_order != GRUG_CELL_ORDER_MORTON)
    return GRUG_ERR_CELL_ORDER;
  return GRUG_OK;
}

GrugStatus grug_configure(GrugDevice* dev, const GrugConfig* config) {
  if (dev == NULL || dev->regs == NULL || config == NULL)
    return GRUG_ERR_ARGUMENT;
  if (grug_is_enabled(dev))
    return GRUG_ERR_ENABLED;
  const GrugStatus status = grug_check_config(config);
  if (status != GRUG_OK)
    return status;
  mmio_write(&dev->regs->CONFIG, MAKE_FIELD(config->grid_log2, CONFIG, GRID_LOG2) |
                                     MAKE_FIELD(config->entry_bytes, CONFIG, ENTRY_BYTES) |
                                     MAKE_FIELD(config->cell_order, CONFIG, CELL_ORDER));
  mmio_write(&dev->regs->HASH_TABLE_BASE,
             MAKE_FIELD(config->hash_table_base, HASH_TABLE_BASE, ADDR));
  mmio_write(&dev->regs->GROUP_TABLE_BASE,
             MAKE_FIELD(config->group_table_base, GROUP_TABLE_BASE, ADDR));
  return GRUG_OK;
}

GrugStatus grug_read_config(const GrugDevice* dev, GrugConfig* config) {
  if (dev == NULL || dev->regs == NULL || config == NULL)
    return GRUG_ERR_ARGUMENT;
  const uint32_t value = mmio_read(&dev->regs->CONFIG);
  config->grid_log2 = FIELD(value, CONFIG, GRID_LOG2);
  config->entry_bytes = FIELD(value, CONFIG, ENTRY_BYTES);
  config->cell_order = FIELD(value, CONFIG, CELL_ORDER);
  config->hash_table_base = FIELD(mmio_read(&dev->regs->HASH_TABLE_BASE), HASH_TABLE_BASE, ADDR);
  config->group_table_base = FIELD(mmio_read(&dev->regs->GROUP_TABLE_BASE), GROUP_TABLE_BASE, ADDR);
  return GRUG_OK;
}

GrugStatus grug_enable(GrugDevice* dev) {
  if (dev == NULL || dev->regs == NULL)
    return GRUG_ERR_ARGUMENT;
  mmio_write(&dev->regs->CTRL, MAKE_FIELD(1u, CTRL, ENABLE));
  return grug_is_enabled(dev) ? GRUG_OK : GRUG_ERR_REFUSED;
}

GrugStatus grug_disable(GrugDevice* dev) {
  if (dev == NULL || dev->regs == NULL)
    return GRUG_ERR_ARGUMENT;
  mmio_write(&dev->regs->CTRL, 0);
  return GRUG_OK;
}

bool grug_is_enabled(const GrugDevice* dev) {
  return FIELD(mmio_read(&dev->regs->STATUS), STATUS, ENABLED) != 0;
}

GrugStatus grug_soft_reset(GrugDevice* dev) {
  if (dev == NULL || dev->regs == NULL)
    return GRUG_ERR_ARGUMENT;
  mmio_write(&dev->regs->CTRL, MAKE_FIELD(1u, CTRL, SOFT_RESET));
  return GRUG_OK;
}

uint32_t grug_error_flags(const GrugDevice* dev) {
  return mmio_read(&dev->regs->ERROR) & GRUG_ERROR_ALL;
}

GrugStatus grug_clear_errors(GrugDevice* dev, uint32_t flags) {
  if (dev == NULL || dev->regs == NULL || (flags & ~(uint32_t)GRUG_ERROR_ALL) != 0)
    return GRUG_ERR_ARGUMENT;
  if (flags != 0)
    mmio_write(&dev->regs->ERROR, flags);
  return GRUG_OK;
}

void grug_set_error_handler(GrugDevice* dev, GrugErrorHandler handler, void* context) {
  dev->on_error = handler;
  dev->on_error_context = context;
}

uint32_t grug_service_errors(GrugDevice* dev) {
  const uint32_t flags = grug_error_flags(dev);
  if (flags == 0)
    return 0;
  if (dev->on_error != NULL)
    dev->on_error(dev->on_error_context, flags);
  mmio_write(&dev->regs->ERROR, flags);
  return flags;
}

GrugStatus grug_enable_interrupts(GrugDevice* dev, uint32_t flags) {
  if (dev == NULL || dev->regs == NULL || (flags & ~(uint32_t)GRUG_ERROR_ALL) != 0)
    return GRUG_ERR_ARGUMENT;
  mmio_write(&dev->regs->INT_ENABLE, flags);
  return GRUG_OK;
}

uint32_t grug_interrupts_enabled(const GrugDevice* dev) {
  return mmio_read(&dev->regs->INT_ENABLE) & GRUG_ERROR_ALL;
}

bool grug_irq_pending(const GrugDevice* dev) {
  return FIELD(mmio_read(&dev->regs->STATUS), STATUS, IRQ) != 0;
}

GrugStatus grug_read_counters(const GrugDevice* dev, GrugCounters* counters) {
  if (dev == NULL || dev->regs == NULL || counters == NULL)
    return GRUG_ERR_ARGUMENT;
  counters->requests = FIELD(mmio_read(&dev->regs->PERF_REQUESTS), PERF_REQUESTS, COUNT);
  counters->rays = FIELD(mmio_read(&dev->regs->PERF_RAYS), PERF_RAYS, COUNT);
  counters->cache_hits = FIELD(mmio_read(&dev->regs->PERF_CACHE_HITS), PERF_CACHE_HITS, COUNT);
  counters->cache_misses =
      FIELD(mmio_read(&dev->regs->PERF_CACHE_MISSES), PERF_CACHE_MISSES, COUNT);
  counters->stall_cycles =
      FIELD(mmio_read(&dev->regs->PERF_STALL_CYCLES), PERF_STALL_CYCLES, COUNT);
  counters->errors = FIELD(mmio_read(&dev->regs->PERF_ERRORS), PERF_ERRORS, COUNT);
  return GRUG_OK;
}

GrugStatus grug_clear_counters(GrugDevice* dev) {
  if (dev == NULL || dev->regs == NULL)
    return GRUG_ERR_ARGUMENT;
  mmio_write(&dev->regs->PERF_CTRL, MAKE_FIELD(1u, PERF_CTRL, CLEAR));
  return GRUG_OK;
}

GrugStatus grug_wait_idle(const GrugDevice* dev, uint32_t max_polls) {
  if (dev == NULL || dev->regs == NULL || max_polls == 0)
    return GRUG_ERR_ARGUMENT;
  for (uint32_t poll = 0; poll < max_polls; ++poll)
    if (FIELD(mmio_read(&dev->regs->STATUS), STATUS, BUSY) == 0)
      return GRUG_OK;
  return GRUG_ERR_TIMEOUT;
}

GrugStatus grug_cache_invalidate(GrugDevice* dev, uint32_t max_polls) {
  const GrugStatus status = grug_wait_idle(dev, max_polls);
  if (status != GRUG_OK)
    return status;
  mmio_write(&dev->regs->CACHE_CTRL, MAKE_FIELD(1u, CACHE_CTRL, INVALIDATE));
  return GRUG_OK;
}

GrugStatus grug_cache_info(const GrugDevice* dev, GrugCacheInfo* info) {
  if (dev == NULL || dev->regs == NULL || info == NULL)
    return GRUG_ERR_ARGUMENT;
  info->size_bytes = FIELD(mmio_read(&dev->regs->CACHE_SIZE), CACHE_SIZE, BYTES);
  info->ways = FIELD(mmio_read(&dev->regs->CACHE_WAYS), CACHE_WAYS, WAYS);
  info->line_bytes = FIELD(mmio_read(&dev->regs->CACHE_LINE), CACHE_LINE, BYTES);
  return GRUG_OK;
}
