/* The frame's host program (docs/frame.md): reads the boot descriptor the loader placed at
   PLATFORM_BOOT_DESCRIPTOR, configures and enables the GrUG unit (GrUG kernel), launches the
   descriptor's frame kernel with one thread per pixel, sleeps until the SIMT completion
   interrupt, reads the unit's counters and sticky errors, and exits through sim-control.

   Exit codes: 0 the frame completed; FRAME_EXIT_* below otherwise (the UART line says why). */
#include "frame_kernels.h"
#include "grug_driver.h"
#include "grug_layout.h"
#include "irq_driver.h"
#include "platform_map.h"
#include "simt_driver.h"

#include <stdint.h>
#include <stdio.h>

#define FRAME_EXIT_DESCRIPTOR 2 /* no valid boot descriptor, or its regions are too small */
#define FRAME_EXIT_DEVICE 3     /* a driver refused: GrUG or SIMT self-check/configuration */
#define FRAME_EXIT_FAULT 4      /* the kernel stopped with a fault */
#define FRAME_EXIT_GRUG_ERROR 5 /* the GrUG unit raised an error flag during the frame */

#define U(x) ((unsigned long)(x))

/* The frame kernels by GRUG_RUN_KERNEL_*. */
static const struct {
  const char* name;
  void (*entry)(void);
} KERNELS[] = {{"kd-tree", frame_kdtree_entry},
               {"GrUG", frame_grug_entry},
               {"BVH", frame_bvh_entry},
               {"GrUG with BVH subtrees", frame_grug_bvh_entry}};

static int region_holds(const GrugRegion* r, uint32_t count, uint32_t element_bytes) {
  return r->base != 0 && (uint64_t)count * element_bytes <= r->size;
}

/* The descriptor's problem, or NULL when the frame can run. */
static const char* check_descriptor(const GrugBootDescriptor* bd) {
  if (bd->magic != GRUG_BOOT_MAGIC)
    return "bad magic (no scene loaded?)";
  if (bd->version != GRUG_LAYOUT_VERSION || bd->descriptor_size != sizeof *bd)
    return "layout version or size differs from this firmware's";
  if (bd->image_width == 0 || bd->image_height == 0 || bd->image_width > 65535u ||
      bd->image_height > 65535u)
    return "image size out of range";
  const uint32_t rays = bd->image_width * bd->image_height;
  if (!region_holds(&bd->framebuffer, rays, sizeof(GrugHit)) ||
      !region_holds(&bd->image, rays, sizeof(uint32_t)) ||
      !region_holds(&bd->ray_stats, rays, sizeof(GrugRayStats)))
    return "an output region is smaller than the image";
  if (bd->ray_list.base ? bd->ray_count == 0 || bd->ray_count > rays ||
                              !region_holds(&bd->ray_list, bd->ray_count, sizeof(uint32_t))
                        : bd->ray_count != rays)
    return "ray count does not fit the image or the ray list";
  if (bd->run_kernel > GRUG_RUN_KERNEL_GRUG_BVH)
    return "unknown run_kernel";
  if ((bd->run_kernel == GRUG_RUN_KERNEL_GRUG || bd->run_kernel == GRUG_RUN_KERNEL_GRUG_BVH) &&
      (bd->grug_hash.base == 0 || bd->grug_groups.base == 0 || bd->group_count == 0))
    return "GrUG kernel without GrUG tables";
  if (bd->run_kernel == GRUG_RUN_KERNEL_BVH && bd->bvh_nodes.base == 0)
    return "BVH kernel without a BVH";
  if (bd->secondary.base) {
    const GrugSecondary* sec = (const GrugSecondary*)bd->secondary.base;
    if (bd->secondary.size < sizeof *sec || sec->shadow_rays > 1u ||
        sec->ao_rays > GRUG_MAX_AO_RAYS || sec->shadow_rays + sec->ao_rays == 0u)
      return "secondary-ray block malformed (shadow_rays 0 or 1, ao_rays 0..64, not both 0)";
    const uint32_t per = sec->shadow_rays + sec->ao_rays;
    if (!region_holds(&sec->hits, rays * per, sizeof(GrugHit)) ||
        !region_holds(&sec->ray_stats, rays * per, sizeof(GrugRayStats)))
      return "a secondary-ray output region is smaller than the image's secondary rays";
  }
  return NULL;
}

/* Launches `threads` threads of the kernel at `entry` and waits for its interrupt: 0, or the
   exit code of what went wrong (the UART line says what). */
static int run_kernel(SimtDevice* simt, uint32_t entry, uint32_t threads) {
  SimtStatus s = simt_launch(simt, entry, PLATFORM_BOOT_DESCRIPTOR, threads);
  SimtFault fault;
  while (s == SIMT_OK || s == SIMT_ERR_TIMEOUT) {
    s = simt_wait(simt, &fault, SIMT_DEFAULT_MAX_WAITS);
    if (s != SIMT_ERR_TIMEOUT)
      break;
  }
  if (s == SIMT_ERR_FAULT) {
    printf("frame: kernel fault: %s at pc 0x%08lx (core %lu warp %lu lane %lu)\n",
           simt_fault_cause_name(fault.cause), U(fault.pc), U(fault.core), U(fault.warp),
           U(fault.lane));
    return FRAME_EXIT_FAULT;
  }
  if (s != SIMT_OK) {
    printf("frame: kernel launch: %s\n", simt_status_name(s));
    return FRAME_EXIT_DEVICE;
  }
  return 0;
}

static int start_grug(GrugDevice* grug, const GrugBootDescriptor* bd) {
  GrugStatus s = grug_init(grug, PLATFORM_GRUG_REGS_BASE);
  if (s == GRUG_OK) {
    const GrugConfig config = {bd->grid_log2, bd->hash_entry_bytes, bd->grug_hash.base,
                               bd->grug_groups.base, bd->cell_order};
    s = grug_configure(grug, &config);
  }
  if (s == GRUG_OK)
    s = grug_enable(grug);
  if (s != GRUG_OK)
    printf("frame: GrUG unit: %s\n", grug_status_name(s));
  return s == GRUG_OK;
}

static int finish_grug(GrugDevice* grug) {
  GrugCounters c;
  grug_read_counters(grug, &c);
  printf("frame: GrUG %lu requests, %lu rays, cache %lu hits %lu misses, %lu stall cycles\n",
         U(c.requests), U(c.rays), U(c.cache_hits), U(c.cache_misses), U(c.stall_cycles));
  const uint32_t errors = grug_error_flags(grug);
  grug_disable(grug);
  if (errors) {
    printf("frame: GrUG error flags 0x%lx (%lu lanes)\n", U(errors), U(c.errors));
    grug_clear_errors(grug, errors);
    return 0;
  }
  return 1;
}

int main(void) {
  const GrugBootDescriptor* bd = (const GrugBootDescriptor*)PLATFORM_BOOT_DESCRIPTOR;
  const char* problem = check_descriptor(bd);
  if (problem) {
    printf("frame: boot descriptor at 0x%08lx: %s\n", U(PLATFORM_BOOT_DESCRIPTOR), problem);
    return FRAME_EXIT_DESCRIPTOR;
  }
  const int use_grug =
      bd->run_kernel == GRUG_RUN_KERNEL_GRUG || bd->run_kernel == GRUG_RUN_KERNEL_GRUG_BVH;
  const uint32_t rays = bd->ray_count;

  GrugDevice grug;
  if (use_grug && !start_grug(&grug, bd))
    return FRAME_EXIT_DEVICE;
  IrqController irqc;
  SimtDevice simt;
  SimtStatus s = irq_init(&irqc, PLATFORM_IRQ_CONTROLLER_BASE) == IRQ_OK
                     ? simt_init(&simt, PLATFORM_SIMT_CONTROL_BASE)
                     : SIMT_ERR_ARGUMENT;
  if (s == SIMT_OK)
    s = simt_attach_irq(&simt, &irqc, PLATFORM_IRQ_SIMT);
  if (s != SIMT_OK) {
    printf("frame: SIMT cluster: %s\n", simt_status_name(s));
    return FRAME_EXIT_DEVICE;
  }
  printf("frame: %s kernel, %lu rays of a %lux%lu image on %lu cores x %lu warps x %lu threads\n",
         KERNELS[bd->run_kernel].name, U(rays), U(bd->image_width), U(bd->image_height),
         U(simt.geometry.cores), U(simt.geometry.warps_per_core), U(simt.geometry.warp_size));

  const uint32_t entry = (uint32_t)(uintptr_t)KERNELS[bd->run_kernel].entry;
  int code = run_kernel(&simt, entry, rays);
  if (code == 0 && bd->secondary.base) {
    const GrugSecondary* sec = (const GrugSecondary*)bd->secondary.base;
    printf("frame: secondary rays: %lu shadow and %lu ambient-occlusion rays per hit\n",
           U(sec->shadow_rays), U(sec->ao_rays));
    code = run_kernel(&simt, (uint32_t)(uintptr_t)frame_secondary_pass_entry, rays);
  }
  if (use_grug && !finish_grug(&grug) && code == 0)
    code = FRAME_EXIT_GRUG_ERROR;
  if (code == 0)
    printf("frame: %lu rays done\n", U(rays));
  return code;
}
