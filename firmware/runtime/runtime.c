#include "runtime.h"

#include <stdio.h>
#include <stdlib.h>

volatile uint64_t tohost __attribute__((section(".tohost"), aligned(64)));
volatile uint64_t fromhost __attribute__((section(".tohost"), aligned(64)));

void grug_putchar(char c) {
  UART->TXDATA = (uint8_t)c;
}

void grug_puts(const char* s) {
  while (*s)
    grug_putchar(*s++);
}

_Noreturn void grug_exit(int code) {
  SIM_CONTROL->EXIT = (uint32_t)code;
  for (;;)
    ;
}

_Noreturn void grug_exit_tohost(int code) {
  volatile uint32_t* words = (volatile uint32_t*)&tohost;
  words[1] = 0;
  words[0] = ((uint32_t)code << 1) | 1u;
  for (;;)
    ;
}

/* picolibc glue: stdout on the UART, exit() through sim-control. */
static int uart_put(char c, FILE* file) {
  (void)file;
  grug_putchar(c);
  return (unsigned char)c;
}
static FILE uart_file = FDEV_SETUP_STREAM(uart_put, NULL, NULL, _FDEV_SETUP_WRITE);
FILE* const stdout = &uart_file;
FILE* const stderr = &uart_file;

void _exit(int code) {
  grug_exit(code);
}
