/* Error responses from targets: a write to sim-control's read-only ID register answers
   TLM_COMMAND_ERROR_RESPONSE and a byte read of it TLM_BURST_ERROR_RESPONSE; each is an access
   fault that the handler takes. tests/cpu checks that bus.host.errors counts both. Exits 0, or
   the number of the first failing check. */
#include "runtime.h"
#include "trap_vector.h"

#include <stdint.h>

int main(void) {
  install_trap_vector();
  SIM_CONTROL->ID = 1;
  if (trap_count != 1 || trap_cause != 7) /* store access fault */
    return 1;
  const uint8_t id_byte = *(volatile const uint8_t*)&SIM_CONTROL->ID;
  (void)id_byte;
  if (trap_count != 2 || trap_cause != 5) /* load access fault */
    return 2;
  if (SIM_CONTROL->ID != 0x53494d43u) /* a good read still works */
    return 3;
  return 0;
}
