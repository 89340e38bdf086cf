/* The random instruction bodies on the host core, every thread in turn: isa_random_states
   holds every state when main() returns (tests/cpu/test_isa_random.cpp reads it by its
   symbol). */
#include "isa_random.h"

IsaRandomState isa_random_states[ISA_RANDOM_STATES];

int main(void) {
  for (uint32_t t = 0; t < ISA_RANDOM_THREADS; ++t)
    isa_random_thread(t, &isa_random_states[t * ISA_RANDOM_BODIES]);
  return 0;
}
