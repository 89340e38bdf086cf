#!/bin/sh
# expect_run.sh STATUS REGEX COMMAND [ARG...]
# Runs COMMAND, prints its combined stdout and stderr, and passes (exit 0) only when COMMAND
# exits with STATUS ("nonzero": any status but 0) AND its combined output matches REGEX
# (Perl syntax, matched against the whole output at once: "." also matches a newline).
# CTest's PASS_REGULAR_EXPRESSION alone ignores the exit status; this checks both.
set -u
if [ $# -lt 3 ]; then
  echo "usage: expect_run.sh STATUS REGEX COMMAND [ARG...]" >&2
  exit 2
fi
want=$1
regex=$2
shift 2
out=$("$@" 2>&1)
got=$?
printf '%s\n' "$out"
fail=0
case $want in
nonzero)
  if [ "$got" -eq 0 ]; then
    echo "expect_run: '$1' exited 0, expected a non-zero status" >&2
    fail=1
  fi
  ;;
*)
  if [ "$got" -ne "$want" ]; then
    echo "expect_run: '$1' exited $got, expected $want" >&2
    fail=1
  fi
  ;;
esac
if ! printf '%s' "$out" | grep -Pzq -- "(?s)$regex"; then
  echo "expect_run: the output of '$1' does not match: $regex" >&2
  fail=1
fi
exit $fail
