/* The program tests/cli/gdb_test.py debugs with gdb-multiarch through grugsim's GDB stub:
 * a call to break at, a loop that writes a watched global, a float computation whose input
 * the debugger changes, and an exit code that shows the change (15, or 20 with scale = 2).
 * Built at -O0 so that every line and local is where the debugger looks for it. */
#include "runtime.h"

#include <stdio.h>

volatile int counter;
float scale = 1.5f;
int result;

int accumulate(int n) {
  int sum = 0;
  for (int i = 0; i < n; ++i) {
    sum += i;
    counter = sum;
  }
  return sum;
}

float scaled(int v) {
  return (float)v * scale;
}

int main(void) {
  int a = accumulate(5);
  result = (int)scaled(a + 0);
  printf("gdb_target: result %d\n", result);
  grug_exit(result);
}
