/* The platform's default memory map, shared by the firmware and the models.
   The platform (models/platform/) owns the map; firmware and tests include this file
   instead of repeating addresses. Each MMIO block spans PLATFORM_MMIO_BLOCK_SIZE bytes. */
#ifndef GRUG_PLATFORM_MAP_H
#define GRUG_PLATFORM_MAP_H

#define PLATFORM_MMIO_BLOCK_SIZE 0x1000u

#define PLATFORM_SIM_CONTROL_BASE 0x10000000u /* exit code, simulation control */
#define PLATFORM_UART_BASE 0x10001000u        /* console output */
#define PLATFORM_IRQ_CONTROLLER_BASE 0x10002000u
#define PLATFORM_SIMT_CONTROL_BASE 0x10010000u /* kernel launch registers */
#define PLATFORM_GRUG_REGS_BASE 0x10020000u    /* GrUG unit registers */

#define PLATFORM_DRAM_BASE 0x80000000u       /* global memory; firmware is linked here */
#define PLATFORM_DRAM_SIZE 0x80000000u       /* up to 2 GiB, sparse */
#define PLATFORM_SIMT_STACK_BASE 0x88000000u /* per-lane stacks, lane-interleaved */
#define PLATFORM_SIMT_STACK_SIZE 0x08000000u
#define PLATFORM_BOOT_DESCRIPTOR 0x90000000u /* scene compiler's boot descriptor, then regions */

/* Interrupt sources of the interrupt controller (bit numbers). */
#define PLATFORM_IRQ_SIMT 0u
#define PLATFORM_IRQ_GRUG 1u

#endif
