/* Never exits: the instruction limit (--max-instructions) stops it. */
#include <stdint.h>

static volatile uint32_t counter;

int main(void) {
  for (;;)
    counter = counter + 1;
}
