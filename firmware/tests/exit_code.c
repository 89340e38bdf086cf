/* Prints a line and exits with code 3: through HTIF tohost when built with EXIT_TOHOST, else
   through exit() (the sim-control EXIT register). tests/cli runs it in every platform mode. */
#include "runtime.h"

#include <stdio.h>
#include <stdlib.h>

int main(void) {
#ifdef EXIT_TOHOST
  printf("exit 3 through tohost\n");
  grug_exit_tohost(3);
#else
  printf("exit 3 through sim-control\n");
  exit(3);
#endif
}
