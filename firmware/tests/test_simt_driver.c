/* The SIMT launch driver and the interrupt-controller driver on the platform's SIMT cluster:
   the host program and its kernels are one ELF (the platform gives the image to the cluster
   too). Launch and wait (asleep in wfi until the completion interrupt), results written by
   the kernel, a faulting kernel (cause, core, warp, lane and the faulting pc), a launch after
   a fault, the refused launches (misaligned entry, zero threads, START while busy), a masked
   interrupt (the bounded wait times out, the kernel goes on), polling without the interrupt,
   and a GrUG error interrupt taken by its handler during a wait. Prints what the test bench
   checks (tests/platform/test_simt_driver.cpp); exits 0, or the number of the failing check. */
#define CHECK_PROGRAM "test_simt_driver"
#include "check.h"
#include "grug_driver.h"
#include "grug_insn.h"
#include "grug_layout.h"
#include "irq_driver.h"
#include "platform_map.h"
#include "simt.h"
#include "simt_driver.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define THREADS 512u
#define SPIN_THREADS 3u
#define WAIT_BOUND 8u
/* A zeroed 128^3 hash table of 2-byte entries in unused global memory: every cell -> group 0. */
#define HASH_TABLE_BASE 0x82000000u

/* ---- Kernels (run on the SIMT lanes) ---- */

typedef struct {
  const uint32_t* in;
  uint32_t* out;
  uint32_t n;
  uint32_t rounds;
} SquareArgs;

typedef struct {
  volatile uint32_t release; /* the kernel spins until the host sets it */
  uint32_t* out;
  uint32_t grug_delay; /* non-zero: thread 0 sends an out-of-range ray to the GrUG unit after
                          that many loop iterations */
} SpinArgs;

typedef struct {
  uint32_t fault_thread; /* the thread that faults */
  uint32_t* out;
} FaultArgs;

static uint32_t square_result(uint32_t t, uint32_t x, uint32_t rounds) {
  for (uint32_t i = 0; i < rounds; ++i)
    x = x * x ^ (t << 20) ^ i;
  return x;
}

SIMT_KERNEL(k_square);
void k_square(void* arg) {
  const SquareArgs* a = (const SquareArgs*)arg;
  const uint32_t t = simt_thread_id();
  if (t < a->n)
    a->out[t] = square_result(t, a->in[t], a->rounds);
}

SIMT_KERNEL(k_spin);
void k_spin(void* arg) {
  SpinArgs* a = (SpinArgs*)arg;
  const uint32_t t = simt_thread_id();
  if (a->grug_delay != 0 && t == 0) {
    for (volatile uint32_t i = 0; i < a->grug_delay; ++i)
      ;
    grug_set_origin(3.0f, 0.0f, 0.0f); /* outside [-1, 1]: ERROR.RANGE */
    grug_set_direction(0.0f, 0.0f, 0.0f);
    (void)grug_trav(0.0f);
  }
  while (a->release == 0)
    ;
  a->out[t] = 0xC0DE0000u | t;
}

/* The entry points SIMT_KERNEL emits (the addresses written to ENTRY_PC). */
void k_square_entry(void);
void k_spin_entry(void);
void k_illegal_entry(void);
void k_bad_load_entry(void);

/* The faulting instructions carry global labels so the host can compare FAULT_PC. */
extern const uint32_t k_illegal_insn[], k_bad_load_insn[];

SIMT_KERNEL(k_illegal);
void k_illegal(void* arg) {
  const FaultArgs* a = (const FaultArgs*)arg;
  const uint32_t t = simt_thread_id();
  if (t == a->fault_thread)
    __asm__ volatile(".globl k_illegal_insn\nk_illegal_insn: .word 0");
  a->out[t] = t;
}

SIMT_KERNEL(k_bad_load);
void k_bad_load(void* arg) {
  const FaultArgs* a = (const FaultArgs*)arg;
  const uint32_t t = simt_thread_id();
  uint32_t v = t;
  if (t == a->fault_thread)
    __asm__ volatile(".globl k_bad_load_insn\nk_bad_load_insn: lw %0, 0(%1)"
                     : "=r"(v)
                     : "r"(0x40000000u)); /* unmapped */
  a->out[t] = v;
}

/* ---- Host program ---- */

static uint32_t in[THREADS], out[THREADS];
static GrugGroup groups[1];
static SquareArgs square_args;
static SpinArgs spin_args;
static FaultArgs fault_args;

static SimtDevice dev;
static IrqController irqc;
static GrugDevice grug;
static volatile uint32_t grug_irqs, grug_irqs_in_wait, in_wait;

static uint32_t addr(const void* p) {
  return (uint32_t)(uintptr_t)p;
}

void grug_irq_vector(void);

/* Called by grug_irq_vector.S. Only the GrUG source may interrupt: simt_wait keeps the SIMT
   completion to itself. Servicing the error releases the spinning kernel. */
void grug_test_trap(void) {
  uint32_t mcause;
  __asm__ volatile("csrr %0, mcause" : "=r"(mcause));
  const uint32_t source = irq_claim(&irqc);
  if (mcause != IRQ_MCAUSE_MACHINE_EXTERNAL || source != PLATFORM_IRQ_GRUG) {
    printf("test_simt_driver: unexpected trap, mcause 0x%08lx source %lu\n", (unsigned long)mcause,
           (unsigned long)source);
    exit(250);
  }
  if (grug_service_errors(&grug) == GRUG_ERROR_RANGE)
    spin_args.release = 1;
  if (irq_ack(&irqc, PLATFORM_IRQ_GRUG) != IRQ_OK)
    exit(251);
  ++grug_irqs;
  grug_irqs_in_wait += in_wait;
}

/* `rounds` sets the kernel's length (a few instructions per round and thread). */
static void launch_square(uint32_t n, uint32_t rounds) {
  for (uint32_t t = 0; t < THREADS; ++t) {
    in[t] = t * 2654435761u % 5000u;
    out[t] = 0xFFFFFFFFu;
  }
  square_args = (SquareArgs){in, out, n, rounds};
  CHECK(simt_launch(&dev, addr(k_square_entry), addr(&square_args), n) == SIMT_OK);
}

static int square_results_ok(uint32_t n) {
  for (uint32_t t = 0; t < THREADS; ++t)
    if (out[t] != (t < n ? square_result(t, in[t], square_args.rounds) : 0xFFFFFFFFu))
      return 0;
  return 1;
}

static void launch_spin(uint32_t grug_delay) {
  memset(out, 0, sizeof out);
  spin_args.release = 0;
  spin_args.out = out;
  spin_args.grug_delay = grug_delay;
  CHECK(simt_launch(&dev, addr(k_spin_entry), addr(&spin_args), SPIN_THREADS) == SIMT_OK);
}

static int spin_results_ok(void) {
  for (uint32_t t = 0; t < THREADS; ++t)
    if (out[t] != (t < SPIN_THREADS ? (0xC0DE0000u | t) : 0u))
      return 0;
  return 1;
}

/* The fault is in thread (cores + 1) * warp_size + 3: launch warp cores + 1 runs on core 1 in
   warp slot 1 (docs/simt.md, dealing threads), lane 3. */
static void check_fault(void (*entry)(void), const uint32_t* insn, SimtFaultCause cause) {
  const SimtGeometry* g = &dev.geometry;
  const uint32_t threads = (g->cores + 2) * g->warp_size;
  CHECK(threads <= THREADS && g->warps_per_core >= 2 && g->cores >= 2);
  fault_args = (FaultArgs){(g->cores + 1) * g->warp_size + 3, out};
  CHECK(simt_launch(&dev, addr(entry), addr(&fault_args), threads) == SIMT_OK);
  SimtFault fault;
  memset(&fault, 0xff, sizeof fault);
  CHECK(simt_wait(&dev, &fault, WAIT_BOUND) == SIMT_ERR_FAULT);
  CHECK(fault.cause == cause);
  CHECK(fault.core == 1 && fault.warp == 1 && fault.lane == 3);
  CHECK(fault.pc == addr(insn));
  CHECK(simt_irq_status(&dev) == 0 && (irq_pending_mask(&irqc) & (1u << PLATFORM_IRQ_SIMT)) == 0);
  printf("fault: %s core %lu warp %lu lane %lu pc 0x%08lx\n", simt_fault_cause_name(fault.cause),
         (unsigned long)fault.core, (unsigned long)fault.warp, (unsigned long)fault.lane,
         (unsigned long)fault.pc);
}

/* The masked wait: simt_irq_ready is false, the bound is reached, the kernel still runs. */
static void check_masked_wait_times_out(void) {
  CHECK(!simt_irq_ready(&dev));
  CHECK(simt_wait(&dev, NULL, WAIT_BOUND) == SIMT_ERR_TIMEOUT);
  CHECK(dev.polls == WAIT_BOUND && simt_busy(&dev) && dev.running);
}

int main(void) {
  /* Init, self-check, geometry. */
  CHECK(irq_init(&irqc, PLATFORM_IRQ_CONTROLLER_BASE) == IRQ_OK);
  CHECK(simt_init(&dev, PLATFORM_SIMT_CONTROL_BASE) == SIMT_OK);
  CHECK(simt_self_check(&dev) == SIMT_OK);
  CHECK(simt_init(NULL, PLATFORM_SIMT_CONTROL_BASE) == SIMT_ERR_ARGUMENT);
  CHECK(strcmp(simt_status_name(SIMT_ERR_TIMEOUT), "SIMT_ERR_TIMEOUT") == 0);
  CHECK(strcmp(simt_status_name((SimtStatus)99), "SIMT_ERR_?") == 0);
  CHECK(strcmp(simt_fault_cause_name(SIMT_FAULT_ACCESS_FAULT), "ACCESS_FAULT") == 0);
  const SimtGeometry* g = &dev.geometry;
  printf("simt geometry: %lu cores x %lu warps x %lu threads, %lu lanes, %lu slots\n",
         (unsigned long)g->cores, (unsigned long)g->warps_per_core, (unsigned long)g->warp_size,
         (unsigned long)g->lanes, (unsigned long)simt_thread_slots(&dev));
  CHECK(simt_irq_enabled(&dev) == 0 && !simt_irq_ready(&dev));
  CHECK(simt_poll(&dev, NULL) == SIMT_ERR_IDLE);
  CHECK(simt_wait(&dev, NULL, WAIT_BOUND) == SIMT_ERR_IDLE);
  CHECK(simt_wait(&dev, NULL, 0) == SIMT_ERR_ARGUMENT);

  /* The interrupt path: device -> controller -> mie.MEIE. */
  CHECK(simt_attach_irq(&dev, &irqc, IRQ_SOURCE_COUNT) == SIMT_ERR_ARGUMENT);
  CHECK(simt_attach_irq(&dev, NULL, PLATFORM_IRQ_SIMT) == SIMT_ERR_ARGUMENT);
  CHECK(simt_attach_irq(&dev, &irqc, PLATFORM_IRQ_SIMT) == SIMT_OK);
  CHECK(simt_irq_enabled(&dev) == SIMT_EVENT_ALL && simt_irq_ready(&dev));
  CHECK(!irq_source_enabled(&irqc, PLATFORM_IRQ_SIMT) && irq_external_enabled());
  CHECK(!irq_global_enabled());

  /* Launch and sleep until the completion interrupt: one STATUS read before wfi, one after. */
  launch_square(THREADS, 1);
  CHECK(dev.running);
  CHECK(simt_wait(&dev, NULL, WAIT_BOUND) == SIMT_OK);
  CHECK(dev.polls >= 1 && dev.polls <= 2);
  CHECK(square_results_ok(THREADS));
  CHECK(!dev.running && !simt_busy(&dev));
  CHECK(simt_irq_status(&dev) == 0 && irq_pending_mask(&irqc) == 0 && irq_raw_mask(&irqc) == 0);
  CHECK(!irq_source_enabled(&irqc, PLATFORM_IRQ_SIMT));
  CHECK(simt_poll(&dev, NULL) == SIMT_ERR_IDLE);
  /* Fewer threads than the buffer: the rest stays untouched. */
  launch_square(37, 1);
  CHECK(simt_wait(&dev, NULL, WAIT_BOUND) == SIMT_OK);
  CHECK(square_results_ok(37));
  printf("square: %lu + 37 threads ok\n", (unsigned long)THREADS);

  /* Refused launches write no register. */
  const uint32_t entry_before = dev.regs->ENTRY_PC, count_before = dev.regs->THREAD_COUNT;
  CHECK(simt_launch(&dev, addr(k_square_entry) + 2, addr(&square_args), 4) == SIMT_ERR_ENTRY);
  CHECK(simt_launch(&dev, 0, addr(&square_args), 4) == SIMT_ERR_ENTRY);
  CHECK(simt_launch(&dev, addr(k_square_entry), addr(&square_args), 0) == SIMT_ERR_THREADS);
  CHECK(simt_launch(NULL, addr(k_square_entry), addr(&square_args), 4) == SIMT_ERR_ARGUMENT);
  CHECK(dev.regs->ENTRY_PC == entry_before && dev.regs->THREAD_COUNT == count_before);
  CHECK(!dev.running && !simt_busy(&dev));

  /* START while busy: the driver refuses; a START written behind its back is ignored by the
     device (the running kernel keeps its three threads). */
  launch_spin(0);
  CHECK(simt_busy(&dev));
  CHECK(simt_launch(&dev, addr(k_square_entry), addr(&square_args), THREADS) == SIMT_ERR_BUSY);
  CHECK(dev.regs->ENTRY_PC == addr(k_spin_entry) && dev.regs->THREAD_COUNT == SPIN_THREADS);
  dev.regs->THREAD_COUNT = THREADS;
  dev.regs->CTRL = SIMT_REGS__CTRL__START_bm;
  CHECK(simt_poll(&dev, NULL) == SIMT_ERR_BUSY);

  /* Masked interrupt, in the device or the core: the bounded wait returns a timeout. */
  CHECK(simt_enable_irq(&dev, 0) == SIMT_OK);
  check_masked_wait_times_out();
  CHECK(simt_enable_irq(&dev, SIMT_EVENT_DONE) == SIMT_OK); /* a fault would not wake */
  check_masked_wait_times_out();
  CHECK(simt_enable_irq(&dev, SIMT_EVENT_ALL) == SIMT_OK);
  irq_external_disable();
  check_masked_wait_times_out();
  irq_external_enable();
  CHECK(simt_enable_irq(&dev, SIMT_EVENT_ALL + 4) == SIMT_ERR_ARGUMENT);
  CHECK(simt_irq_ready(&dev));
  /* Unmasked again: release the kernel; the wait sleeps until it ends. */
  spin_args.release = 1;
  CHECK(simt_wait(&dev, NULL, WAIT_BOUND) == SIMT_OK);
  CHECK(dev.polls <= 2);
  CHECK(spin_results_ok());
  printf("busy and masked: ok\n");

  /* Faults: the report names the faulting instruction; a launch after a fault works. */
  check_fault(k_illegal_entry, k_illegal_insn, SIMT_FAULT_ILLEGAL_INSTRUCTION);
  check_fault(k_bad_load_entry, k_bad_load_insn, SIMT_FAULT_ACCESS_FAULT);
  launch_square(THREADS, 1);
  CHECK(simt_wait(&dev, NULL, WAIT_BOUND) == SIMT_OK);
  CHECK(square_results_ok(THREADS));

  /* Polling without the interrupt: simt_poll, and simt_wait reading STATUS until the end (how
     many reads depends on the mode: a loosely timed core may see a short kernel done at once). */
  CHECK(simt_enable_irq(&dev, 0) == SIMT_OK);
  launch_square(THREADS / 2, 50);
  uint32_t polls = 0;
  SimtStatus polled;
  while ((polled = simt_poll(&dev, NULL)) == SIMT_ERR_BUSY && polls < SIMT_DEFAULT_MAX_WAITS)
    ++polls;
  CHECK(polled == SIMT_OK);
  CHECK(square_results_ok(THREADS / 2));
  launch_square(THREADS, 50);
  CHECK(simt_wait(&dev, NULL, SIMT_DEFAULT_MAX_WAITS) == SIMT_OK);
  CHECK(square_results_ok(THREADS));
  /* An ACK while the device still drives its line: refused in effect, the request stays. */
  launch_square(THREADS, 1);
  for (polls = 0; simt_busy(&dev) && polls < SIMT_DEFAULT_MAX_WAITS; ++polls)
    ;
  CHECK(!simt_busy(&dev) && simt_irq_status(&dev) == SIMT_EVENT_DONE);
  CHECK(simt_enable_irq(&dev, SIMT_EVENT_ALL) == SIMT_OK); /* the line rises */
  CHECK(irq_ack(&irqc, PLATFORM_IRQ_SIMT) == IRQ_ERR_LINE_HIGH);
  CHECK(irq_pending_mask(&irqc) == (1u << PLATFORM_IRQ_SIMT) && irq_claim(&irqc) == IRQ_NO_SOURCE);
  CHECK(simt_poll(&dev, NULL) == SIMT_OK && irq_pending_mask(&irqc) == 0);
  CHECK(square_results_ok(THREADS));
  printf("polling: %lu polls ok\n", (unsigned long)dev.polls);

  /* Another source's interrupt during a wait with mstatus.MIE set: its handler runs (and
     releases the kernel), the SIMT completion still goes to simt_wait. */
  CHECK(grug_init(&grug, PLATFORM_GRUG_REGS_BASE) == GRUG_OK);
  const GrugConfig config = {7, 2, HASH_TABLE_BASE, addr(&groups[0]), GRUG_CELL_ORDER_XMAJOR};
  CHECK(grug_configure(&grug, &config) == GRUG_OK);
  CHECK(grug_enable(&grug) == GRUG_OK);
  CHECK(grug_enable_interrupts(&grug, GRUG_ERROR_RANGE) == GRUG_OK);
  CHECK(irq_set_trap_vector(grug_irq_vector) == IRQ_OK);
  CHECK(irq_set_trap_vector(NULL) == IRQ_ERR_ARGUMENT);
  CHECK(irq_enable_source(&irqc, PLATFORM_IRQ_GRUG) == IRQ_OK);
  CHECK(irq_claim(&irqc) == IRQ_NO_SOURCE);
  irq_global_enable();
  launch_spin(2000); /* the ray comes long after the host is asleep in simt_wait */
  in_wait = 1;
  CHECK(simt_wait(&dev, NULL, WAIT_BOUND) == SIMT_OK);
  in_wait = 0;
  CHECK(irq_global_enabled()); /* restored */
  CHECK(grug_irqs == 1 && grug_irqs_in_wait == 1 && spin_results_ok());
  CHECK(!irq_source_enabled(&irqc, PLATFORM_IRQ_SIMT) && irq_pending_mask(&irqc) == 0);
  CHECK(irq_enable_source(&irqc, 7) == IRQ_ERR_ARGUMENT && irq_ack(&irqc, 7) == IRQ_ERR_ARGUMENT);
  printf("grug interrupt during the wait: ok\n");
  return 0;
}
