/* The start of the reference programs that run under QEMU's Linux user mode (qemu-riscv32):
   linux_user.c's _start calls linux_main(), writes the bytes it returns to stdout and exits
   with 0 (1 when the write fails). No C library and no M-mode CSR: Linux starts the program
   with the FPU on, sp set and .bss zeroed. */
#ifndef GRUG_LINUX_USER_H
#define GRUG_LINUX_USER_H

/* Computes the program's output: returns its address and sets *size. */
const void* linux_main(unsigned long* size);

#endif
