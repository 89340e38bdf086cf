/* picolibc printf on the UART, then exit through HTIF tohost. */
#include "runtime.h"

#include <stdio.h>

int main(void) {
  printf("hello %d %s %.2f\n", 42, "grug", 3.25);
  grug_exit_tohost(0);
}
