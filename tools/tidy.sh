#!/usr/bin/env bash
# Runs clang-tidy with the project's .clang-tidy on every source file of the models, the TLM
# library and the scene compiler (the compile commands of a configured build, default
# build/release); exits 1 naming each finding, 0 when there is none.
#   tools/tidy.sh [BUILD_DIR] [-j N]        (TIDY_FILES=REGEX: only the files it matches)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build=build/release
jobs=$(nproc)
while [ $# -gt 0 ]; do
  case $1 in
  -j) jobs=$2; shift 2 ;;
  *) build=$1; shift ;;
  esac
done
if [ ! -f "$build/compile_commands.json" ]; then
  echo "tidy: $build/compile_commands.json not found: configure first (cmake --preset release)" >&2
  exit 2
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# -Wno-unknown-warning-option: the build's GCC-only flags (e.g. -Wshadow=local).
status=0
run-clang-tidy -p "$build" -j "$jobs" -quiet -extra-arg=-Wno-unknown-warning-option \
  "$PWD/${TIDY_FILES:-(models|tlm|scenes)/.*\.cpp}$" >"$log" 2>&1 || status=$?
findings=$(sed 's/\x1b\[[0-9;]*m//g' "$log" | grep -E '^[^ ]+:[0-9]+:[0-9]+: (warning|error): ' |
  sed "s|^$PWD/||" | sort -u || true)
files=$(sed 's/\x1b\[[0-9;]*m//g' "$log" | grep -c '^clang-tidy' || true)
if [ -n "$findings" ]; then
  printf '%s\n' "$findings"
  echo "tidy: $(printf '%s\n' "$findings" | wc -l) finding(s) in $files files" >&2
  exit 1
fi
if [ "$status" -ne 0 ]; then
  sed 's/\x1b\[[0-9;]*m//g' "$log" | tail -20 >&2
  echo "tidy: run-clang-tidy failed (status $status) without a finding" >&2
  exit 1
fi
echo "tidy: $files files, no finding"
