/* CHECK(condition) for the self-checking firmware tests: checks are numbered in the order they
   run; the first that fails prints "<CHECK_PROGRAM>: check N failed at line L: <condition>" and
   exits with N. Define CHECK_PROGRAM (a string literal) before including. */
#ifndef GRUG_TEST_CHECK_H
#define GRUG_TEST_CHECK_H

#include <stdio.h>
#include <stdlib.h>

static int check_number;

static void check(int ok, const char* what, int line) {
  ++check_number;
  if (!ok) {
    printf(CHECK_PROGRAM ": check %d failed at line %d: %s\n", check_number, line, what);
    exit(check_number);
  }
}
#define CHECK(condition) check((condition) ? 1 : 0, #condition, __LINE__)

#endif
