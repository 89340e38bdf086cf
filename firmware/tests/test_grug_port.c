/* The host core's GrUG accelerator port: grug.seto/grug.setd then two grug.trav; the test
   bench's unit answers bits(tmin) ^ 0x5a5a. Exits through tohost (no MMIO): 0, or the number
   of the wrong result. */
#include "grug_insn.h"
#include "runtime.h"

#include <stdint.h>
#include <string.h>

static uint32_t expected(float tmin) {
  uint32_t bits;
  memcpy(&bits, &tmin, sizeof bits);
  return bits ^ 0x5a5au;
}

int main(void) {
  grug_set_origin(1.0f, 2.0f, 3.0f);
  grug_set_direction(4.0f, 5.0f, 6.0f);
  if (grug_trav(0.5f) != expected(0.5f))
    grug_exit_tohost(1);
  grug_set_origin(-1.0f, -2.0f, -3.0f);
  if (grug_trav(0.25f) != expected(0.25f))
    grug_exit_tohost(2);
  grug_exit_tohost(0);
}
