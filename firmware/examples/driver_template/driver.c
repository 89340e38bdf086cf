/* A small driver built out of tree against the installed grugsim firmware kit: it reads the
   GrUG unit's ID and VERSION registers through the generated register header, runs the GrUG
   driver's self-check and soft reset (grug_init), prints what it found on the UART and exits
   with the driver's status (0: GRUG_OK). */
#include "generated/grug_regs.h"
#include "grug_driver.h"
#include "platform_map.h"

#include <inttypes.h>
#include <stdio.h>

int main(void) {
  volatile grug_regs_t* regs = (volatile grug_regs_t*)PLATFORM_GRUG_REGS_BASE;
  const uint32_t id = regs->ID;
  const uint32_t version = regs->VERSION;
  printf("GrUG at 0x%08" PRIx32 ": ID 0x%08" PRIx32 " '%c%c%c%c', version %" PRIu32 ".%" PRIu32
         "\n",
         (uint32_t)PLATFORM_GRUG_REGS_BASE, id, (char)(id >> 24), (char)(id >> 16), (char)(id >> 8),
         (char)id, (version & GRUG_REGS__VERSION__MAJOR_bm) >> GRUG_REGS__VERSION__MAJOR_bp,
         (version & GRUG_REGS__VERSION__MINOR_bm) >> GRUG_REGS__VERSION__MINOR_bp);

  GrugDevice dev;
  const GrugStatus status = grug_init(&dev, PLATFORM_GRUG_REGS_BASE);
  printf("grug_init: %s\n", grug_status_name(status));
  if (status != GRUG_OK)
    return (int)status;
  GrugCacheInfo cache;
  if (grug_cache_info(&dev, &cache) == GRUG_OK)
    printf("hash-table cache: %" PRIu32 " bytes, %" PRIu32 " ways, %" PRIu32 "-byte lines\n",
           cache.size_bytes, cache.ways, cache.line_bytes);
  return (int)status;
}
