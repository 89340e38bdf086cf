/* The differential vectors under QEMU's Linux user mode (qemu-riscv32), the reference: every
   record to stdout as raw little-endian words (linux_user.c). */
#include "fp_vectors.h"
#include "linux_user.h"

static FpvRecord records[FPV_RECORDS];

const void* linux_main(unsigned long* size) {
  fpv_run(0, 1, records);
  *size = sizeof records;
  return records;
}
