/* The project's instruction tests (firmware/isa: rv32im.S, fp.c) as SIMT kernels: every
   thread runs the test's main() on its own lane; its exit code (0, or the number of the first
   failing check) goes to word THREAD_ID of the buffer at ARG_PTR and the thread exits.
   tests/simt/test_simt_isa.cpp checks every lane's word. The tests call exit() on failure, so
   this image defines it (it replaces the C library's). */
#include "simt.h"

#include <stdint.h>

int main(void);

static volatile uint32_t* results;

__attribute__((noreturn)) void exit(int code) {
  results[simt_thread_id()] = (uint32_t)code;
  simt_exit();
}

void simt_main(void* arg) {
  results = (volatile uint32_t*)arg;
  exit(main());
}
