/* The random instruction bodies of firmware/isa/isa_random.h on SIMT lanes: thread t writes
   its states to ((IsaRandomState*)ARG_PTR)[t * ISA_RANDOM_BODIES ...] (launch
   ISA_RANDOM_THREADS threads; tests/simt/test_simt_isa_random.cpp compares them with QEMU's). */
#include "isa_random.h"
#include "simt.h"

void simt_main(void* arg) {
  const uint32_t t = simt_thread_id();
  isa_random_thread(t, (IsaRandomState*)arg + t * ISA_RANDOM_BODIES);
}
