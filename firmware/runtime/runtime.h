/* Bare-metal runtime of the host-core firmware: console output and exit. */
#ifndef GRUG_RUNTIME_H
#define GRUG_RUNTIME_H

#include "generated/sim_control_regs.h"
#include "generated/uart_regs.h"
#include "platform_map.h"

#include <stdint.h>

/* The platform's sim-control (EXIT ends the run) and UART (TXDATA prints a byte) blocks. */
#define SIM_CONTROL ((volatile sim_control_regs_t*)PLATFORM_SIM_CONTROL_BASE)
#define UART ((volatile uart_regs_t*)PLATFORM_UART_BASE)

/* HTIF words (Spike convention): writing (code << 1) | 1 to tohost exits with code. */
extern volatile uint64_t tohost;
extern volatile uint64_t fromhost;

void grug_putchar(char c);
void grug_puts(const char* s);
/* Ends the run through the sim-control register. */
_Noreturn void grug_exit(int code);
/* Ends the run through HTIF tohost instead (what riscv-tests and Spike programs do). */
_Noreturn void grug_exit_tohost(int code);

#endif
