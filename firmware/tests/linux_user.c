#include "linux_user.h"

static long linux_call(long n, long a0_, long a1_, long a2_) {
  register long a0 __asm__("a0") = a0_;
  register long a1 __asm__("a1") = a1_;
  register long a2 __asm__("a2") = a2_;
  register long a7 __asm__("a7") = n;
  __asm__ volatile("ecall" : "+r"(a0) : "r"(a1), "r"(a2), "r"(a7) : "memory");
  return a0;
}
enum { LINUX_WRITE = 64, LINUX_EXIT = 93 };

__attribute__((noreturn, used)) void linux_user_start(void) {
  unsigned long size = 0;
  const char* p = (const char*)linux_main(&size);
  long left = (long)size, status = 0;
  while (left > 0) {
    const long n = linux_call(LINUX_WRITE, 1, (long)p, left);
    if (n <= 0) {
      status = 1;
      break;
    }
    p += n;
    left -= n;
  }
  linux_call(LINUX_EXIT, status, 0, 0);
  for (;;) {
  }
}

__asm__(".section .text.init, \"ax\"\n"
        ".globl _start\n"
        "_start:\n"
        ".option push\n"
        ".option norelax\n"
        "  la gp, __global_pointer$\n"
        ".option pop\n"
        "  call linux_user_start\n");
