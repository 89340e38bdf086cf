/* The differential vectors of firmware/isa/fp_vectors.h on SIMT lanes: thread t records
   vectors t, t + threads, ... of every group into the record array at ARG_PTR
   (tests/simt/test_simt_fp_reference.cpp compares it with the QEMU reference). */
#include "fp_vectors.h"
#include "simt.h"

void simt_main(void* arg) {
  fpv_run(simt_thread_id(), simt_thread_count(), (FpvRecord*)arg);
}
