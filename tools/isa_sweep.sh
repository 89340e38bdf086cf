#!/usr/bin/env bash
# The ISA differential tests over many draws: for each N in FIRST..LAST, the firmware is built
# (through its own CMake project, in BUILD/isa_sweep) with the random instruction bodies of
# generator seed N and the F and M vectors of FPV_SALT N, and each program's results are
# compared byte for byte with QEMU's (qemu-riscv32, Linux user mode):
#   bodies  on the host core (grugsim elf --dump), on SIMT lanes under IPDOM in functional
#           mode and under MinSP-PC in timed mode (grugsim kernel --dump);
#   vectors on the host core and on SIMT lanes (functional).
# The ctest suite runs seed 1 and the default salt, and names the words that differ; run the
# suite's tests on a build configured with -DGRUG_ISA_RANDOM_SEED=N (firmware) for the details
# of a seed that differs here. Prints a line per N and a summary; exits 1 if any differ.
#
# Usage: tools/isa_sweep.sh FIRST LAST [BUILD]   (BUILD: a built simulator folder, build/release)
set -euo pipefail

if [ $# -lt 2 ]; then
  echo "usage: tools/isa_sweep.sh FIRST LAST [BUILD]" >&2
  exit 2
fi
first=$1
last=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$(cd "${3:-$here/build/release}" && pwd)
grugsim=$build/grugsim
if [ ! -x "$grugsim" ]; then
  echo "isa_sweep: no simulator at $grugsim (build it first)" >&2
  exit 2
fi
command -v qemu-riscv32 > /dev/null || {
  echo "isa_sweep: qemu-riscv32 is not on PATH (tools/setup.sh installs qemu-user)" >&2
  exit 2
}
fw=$build/isa_sweep
work=$fw/results
mkdir -p "$work"
export SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1

# Bytes of an ELF symbol (its st_size).
symbol_size() {
  local hex
  hex=$(riscv64-unknown-elf-nm -S "$1" | awk -v s="$2" '$4 == s { print $2 }')
  echo $((16#$hex))
}

# Runs "$@" with its output to $work/$name.bin; prints eq or DIFF against $work/$ref.bin.
same() {
  local ref=$1 name=$2
  shift 2
  if "$@" > "$work/$name.log" 2>&1 && cmp -s "$work/$ref.bin" "$work/$name.bin"; then
    echo -n " $name=eq"
  else
    echo -n " $name=DIFF"
    return 1
  fi
}

failed=0
for n in $(seq "$first" "$last"); do
  cmake -S "$here/firmware" -B "$fw" -G Ninja \
    -DCMAKE_TOOLCHAIN_FILE="$here/cmake/riscv32-toolchain.cmake" -DCMAKE_BUILD_TYPE=Release \
    -DGRUG_ISA_RANDOM_SEED="$n" -DGRUG_FPV_SALT="$n" > "$work/configure.log"
  cmake --build "$fw" --target isa_random_host isa_random_linux simt_isa_random \
    fp_vectors_host fp_vectors_linux simt_fp_vectors > "$work/build.log"
  t=$fw/tests
  s=$fw/simt/tests
  states=$(symbol_size "$t/isa_random_host.elf" isa_random_states)
  records=$(symbol_size "$t/fp_vectors_host.elf" fpv_records)
  threads=$((states / 2080)) # 4 bodies x sizeof(IsaRandomState) = 4 x 520 bytes per thread
  line="$n:"
  ok=1
  qemu-riscv32 "$t/isa_random_linux.elf" > "$work/bodies_qemu.bin"
  qemu-riscv32 "$t/fp_vectors_linux.elf" > "$work/vectors_qemu.bin"
  line+=$(same bodies_qemu bodies_host "$grugsim" elf "$t/isa_random_host.elf" \
    --dump "isa_random_states:$states=$work/bodies_host.bin") || ok=0
  line+=$(same bodies_qemu bodies_simt "$grugsim" kernel "$s/simt_isa_random.elf" \
    --threads "$threads" --arg 0x80200000 --dump "0x80200000:$states=$work/bodies_simt.bin") ||
    ok=0
  line+=$(same bodies_qemu bodies_simt_timed "$grugsim" kernel "$s/simt_isa_random.elf" \
    --threads "$threads" --arg 0x80200000 --mode timed --set simt.reconvergence=minsp_pc \
    --dump "0x80200000:$states=$work/bodies_simt_timed.bin") || ok=0
  line+=$(same vectors_qemu vectors_host "$grugsim" elf "$t/fp_vectors_host.elf" \
    --dump "fpv_records:$records=$work/vectors_host.bin") || ok=0
  line+=$(same vectors_qemu vectors_simt "$grugsim" kernel "$s/simt_fp_vectors.elf" \
    --threads 77 --arg 0x80200000 --dump "0x80200000:$records=$work/vectors_simt.bin") || ok=0
  echo "$line"
  [ "$ok" = 1 ] || failed=$((failed + 1))
done
echo "isa_sweep: $((last - first + 1 - failed)) of $((last - first + 1)) draws match QEMU" \
  "(seeds and salts $first-$last; results in $work)"
[ "$failed" = 0 ]
