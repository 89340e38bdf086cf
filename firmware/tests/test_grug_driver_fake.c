/* The GrUG driver's paths the real unit cannot produce on demand, against a register block
   in RAM: a wrong ID or version (init writes nothing), a unit that stays busy (bounded polls
   return GRUG_ERR_TIMEOUT, the cache is not touched), a unit that does not accept ENABLE.
   Exits 0, or the number of the first failing check. */
#define CHECK_PROGRAM "test_grug_driver_fake"
#include "check.h"
#include "grug_driver.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#define UNTOUCHED 0xA5A5A5A5u

static grug_regs_t fake;

static void reset_fake(uint32_t id, uint32_t major, uint32_t minor) {
  volatile uint32_t* word = (volatile uint32_t*)&fake;
  for (uint32_t i = 0; i < sizeof fake / sizeof(uint32_t); ++i)
    word[i] = UNTOUCHED;
  fake.ID = id;
  fake.VERSION = (major << GRUG_REGS__VERSION__MAJOR_bp) | (minor << GRUG_REGS__VERSION__MINOR_bp);
  fake.STATUS = 0;
}

int main(void) {
  GrugDevice dev;
  const uintptr_t base = (uintptr_t)&fake;

  /* Self-check failures: nothing is written. */
  reset_fake(0, GRUG_DRIVER_VERSION_MAJOR, GRUG_DRIVER_VERSION_MINOR);
  CHECK(grug_init(&dev, base) == GRUG_ERR_ID);
  CHECK(fake.CTRL == UNTOUCHED && fake.INT_ENABLE == UNTOUCHED);
  reset_fake(GRUG_DRIVER_ID, GRUG_DRIVER_VERSION_MAJOR + 1, GRUG_DRIVER_VERSION_MINOR);
  CHECK(grug_init(&dev, base) == GRUG_ERR_VERSION);
  CHECK(fake.CTRL == UNTOUCHED && fake.INT_ENABLE == UNTOUCHED);
  CHECK(grug_init(&dev, 0) == GRUG_ERR_ARGUMENT);

  /* A newer minor version is compatible; init soft-resets and masks the interrupt. */
  reset_fake(GRUG_DRIVER_ID, GRUG_DRIVER_VERSION_MAJOR, GRUG_DRIVER_VERSION_MINOR + 1);
  CHECK(grug_init(&dev, base) == GRUG_OK);
  CHECK(fake.CTRL == GRUG_REGS__CTRL__SOFT_RESET_bm && fake.INT_ENABLE == 0);

  /* Busy forever: every wait is bounded. */
  fake.STATUS = GRUG_REGS__STATUS__BUSY_bm;
  fake.CACHE_CTRL = 0;
  CHECK(grug_wait_idle(&dev, 1) == GRUG_ERR_TIMEOUT);
  CHECK(grug_wait_idle(&dev, 1000) == GRUG_ERR_TIMEOUT);
  CHECK(grug_cache_invalidate(&dev, 1000) == GRUG_ERR_TIMEOUT);
  CHECK(fake.CACHE_CTRL == 0);
  fake.STATUS = 0;
  CHECK(grug_cache_invalidate(&dev, 1) == GRUG_OK);
  CHECK(fake.CACHE_CTRL == GRUG_REGS__CACHE_CTRL__INVALIDATE_bm);

  /* ENABLE that never shows in STATUS is reported as refused. */
  const GrugConfig config = {8, 4, 0x90000000u, 0x90100000u, GRUG_CELL_ORDER_XMAJOR};
  CHECK(grug_configure(&dev, &config) == GRUG_OK);
  CHECK(fake.CONFIG ==
        ((8u << GRUG_REGS__CONFIG__GRID_LOG2_bp) | (4u << GRUG_REGS__CONFIG__ENTRY_BYTES_bp)));
  CHECK(fake.HASH_TABLE_BASE == 0x90000000u && fake.GROUP_TABLE_BASE == 0x90100000u);
  CHECK(grug_enable(&dev) == GRUG_ERR_REFUSED);

  /* While STATUS reports enabled, configure writes nothing. */
  fake.STATUS = GRUG_REGS__STATUS__ENABLED_bm;
  fake.CONFIG = UNTOUCHED;
  CHECK(grug_configure(&dev, &config) == GRUG_ERR_ENABLED);
  CHECK(fake.CONFIG == UNTOUCHED);
  return 0;
}
