/* The SIMT driver's paths the real cluster cannot produce on demand, against a register block
   in RAM: a wrong ID, version or geometry and a cluster already busy (init writes nothing), the
   launch sequence as register writes, a kernel that never ends (the bounded wait times out
   without an interrupt), and a launch that ends with neither DONE nor FAULT (a device reset).
   Exits 0, or the number of the first failing check. */
#define CHECK_PROGRAM "test_simt_driver_fake"
#include "check.h"
#include "simt_driver.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#define UNTOUCHED 0xA5A5A5A5u

static simt_regs_t fake;

static void reset_fake(uint32_t id, uint32_t major, uint32_t minor) {
  volatile uint32_t* word = (volatile uint32_t*)&fake;
  for (uint32_t i = 0; i < sizeof fake / sizeof(uint32_t); ++i)
    word[i] = UNTOUCHED;
  fake.ID = id;
  fake.VERSION = (major << SIMT_REGS__VERSION__MAJOR_bp) | (minor << SIMT_REGS__VERSION__MINOR_bp);
  fake.STATUS = 0;
  fake.NUM_CORES = 2;
  fake.NUM_WARPS = 3;
  fake.WARP_SIZE = 16;
  fake.NUM_LANES = 8;
}

static int untouched(void) {
  return fake.IRQ_ENABLE == UNTOUCHED && fake.IRQ_STATUS == UNTOUCHED &&
         fake.ENTRY_PC == UNTOUCHED && fake.CTRL == UNTOUCHED;
}

int main(void) {
  SimtDevice dev;
  const uintptr_t base = (uintptr_t)&fake;

  /* Self-check and geometry failures: nothing is written. */
  reset_fake(0x47525547u, SIMT_DRIVER_VERSION_MAJOR, SIMT_DRIVER_VERSION_MINOR); /* 'GRUG' */
  CHECK(simt_init(&dev, base) == SIMT_ERR_ID && untouched());
  reset_fake(SIMT_DRIVER_ID, SIMT_DRIVER_VERSION_MAJOR + 1, 0);
  CHECK(simt_init(&dev, base) == SIMT_ERR_VERSION && untouched());
  reset_fake(SIMT_DRIVER_ID, SIMT_DRIVER_VERSION_MAJOR - 1, 0xffff);
  CHECK(simt_init(&dev, base) == SIMT_ERR_VERSION && untouched());
  reset_fake(SIMT_DRIVER_ID, SIMT_DRIVER_VERSION_MAJOR, 0);
  fake.NUM_LANES = 0;
  CHECK(simt_init(&dev, base) == SIMT_ERR_GEOMETRY && untouched());
  reset_fake(SIMT_DRIVER_ID, SIMT_DRIVER_VERSION_MAJOR, 0);
  fake.WARP_SIZE = SIMT_MAX_WARP_SIZE + 1;
  CHECK(simt_init(&dev, base) == SIMT_ERR_GEOMETRY && untouched());
  reset_fake(SIMT_DRIVER_ID, SIMT_DRIVER_VERSION_MAJOR, 0);
  fake.STATUS = SIMT_REGS__STATUS__BUSY_bm;
  CHECK(simt_init(&dev, base) == SIMT_ERR_BUSY && untouched());
  CHECK(simt_init(&dev, 0) == SIMT_ERR_ARGUMENT);

  /* A newer minor version is accepted; init masks and clears the interrupt. */
  reset_fake(SIMT_DRIVER_ID, SIMT_DRIVER_VERSION_MAJOR, SIMT_DRIVER_VERSION_MINOR + 3);
  CHECK(simt_init(&dev, base) == SIMT_OK);
  CHECK(fake.IRQ_ENABLE == 0 && fake.IRQ_STATUS == SIMT_EVENT_ALL);
  CHECK(dev.geometry.cores == 2 && dev.geometry.warps_per_core == 3 &&
        dev.geometry.warp_size == 16 && dev.geometry.lanes == 8);
  CHECK(simt_thread_slots(&dev) == 96);
  CHECK(dev.irqc == NULL && !simt_irq_ready(&dev));

  /* The launch: events cleared, then ENTRY_PC, ARG_PTR, THREAD_COUNT and CTRL.START. */
  fake.IRQ_STATUS = UNTOUCHED;
  CHECK(simt_launch(&dev, 0x80001236u, 0x80002000u, 100) == SIMT_ERR_ENTRY);
  CHECK(fake.IRQ_STATUS == UNTOUCHED && fake.CTRL == UNTOUCHED);
  CHECK(simt_launch(&dev, 0x80001230u, 0x80002000u, 100) == SIMT_OK);
  CHECK(fake.IRQ_STATUS == SIMT_EVENT_ALL && fake.ENTRY_PC == 0x80001230u &&
        fake.ARG_PTR == 0x80002000u && fake.THREAD_COUNT == 100 &&
        fake.CTRL == SIMT_REGS__CTRL__START_bm);
  /* Not collected yet: a second launch is refused even though STATUS is not busy. */
  fake.CTRL = UNTOUCHED;
  CHECK(simt_launch(&dev, 0x80001230u, 0, 1) == SIMT_ERR_BUSY && fake.CTRL == UNTOUCHED);

  /* A kernel that never ends, no interrupt: the wait reads STATUS max_waits times. */
  fake.STATUS = SIMT_REGS__STATUS__BUSY_bm;
  CHECK(simt_wait(&dev, NULL, 5) == SIMT_ERR_TIMEOUT && dev.polls == 5 && dev.running);
  CHECK(simt_wait(&dev, NULL, 1) == SIMT_ERR_TIMEOUT && dev.polls == 1);
  CHECK(simt_busy(&dev) && simt_poll(&dev, NULL) == SIMT_ERR_BUSY);

  /* Neither DONE nor FAULT: aborted, and collected. */
  fake.STATUS = 0;
  CHECK(simt_wait(&dev, NULL, 5) == SIMT_ERR_ABORTED && dev.polls == 1 && !dev.running);
  CHECK(simt_poll(&dev, NULL) == SIMT_ERR_IDLE);

  /* A fault: every FAULT_INFO field and FAULT_PC reach the SimtFault. */
  CHECK(simt_launch(&dev, 0x80001230u, 0, 1) == SIMT_OK);
  fake.FAULT_INFO = (7u << SIMT_REGS__FAULT_INFO__CORE_bp) |
                    (2u << SIMT_REGS__FAULT_INFO__WARP_bp) |
                    (13u << SIMT_REGS__FAULT_INFO__LANE_bp) |
                    ((uint32_t)SIMT_FAULT_BUS_ERROR << SIMT_REGS__FAULT_INFO__CAUSE_bp);
  fake.FAULT_PC = 0x80000abcu;
  fake.STATUS = SIMT_REGS__STATUS__FAULT_bm;
  SimtFault f;
  CHECK(simt_poll(&dev, &f) == SIMT_ERR_FAULT);
  CHECK(f.cause == SIMT_FAULT_BUS_ERROR && f.core == 7 && f.warp == 2 && f.lane == 13 &&
        f.pc == 0x80000abcu);

  /* Event masks. */
  CHECK(simt_enable_irq(&dev, SIMT_EVENT_DONE) == SIMT_OK && fake.IRQ_ENABLE == SIMT_EVENT_DONE);
  CHECK(simt_clear_irq(&dev, 8) == SIMT_ERR_ARGUMENT);
  CHECK(simt_read_fault(&dev, NULL) == SIMT_ERR_ARGUMENT);
  return 0;
}
