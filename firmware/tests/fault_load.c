/* Loads from an unmapped address with no trap handler: a load access fault report. */
#include <stdint.h>

int main(void) {
  return (int)*(volatile uint32_t*)0x20000000u;
}
