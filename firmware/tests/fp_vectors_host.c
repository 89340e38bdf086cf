/* The differential vectors on the host core: fpv_records holds every record when main()
   returns (tests/cpu/test_fp_reference.cpp reads it by its symbol). */
#include "fp_vectors.h"

FpvRecord fpv_records[FPV_RECORDS];

int main(void) {
  fpv_run(0, 1, fpv_records);
  return 0;
}
