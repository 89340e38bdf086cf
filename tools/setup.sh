#!/usr/bin/env bash
# Installs everything the project needs on a fresh Debian 12 machine (run as root).
# Idempotent: a second run checks what is there and does nothing slow.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

DEBIAN_PACKAGES=(
  # build
  build-essential cmake ninja-build pkg-config git
  # simulator dependencies
  libsystemc-dev libembree-dev libtinygltf-dev libglm-dev libopenimageio-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libelf-dev zlib1g-dev
  # firmware toolchain; QEMU's RISC-V user mode is the F and M tests' independent reference;
  # gdb-multiarch drives the GDB stub's tests (docs/gdb.md)
  gcc-riscv64-unknown-elf picolibc-riscv64-unknown-elf qemu-user gdb-multiarch
  # formatting, linting, fuzzing
  clang clang-format clang-tidy libclang-rt-14-dev
  # plots and register generation
  python3 python3-venv python3-matplotlib python3-numpy
)

missing=()
for p in "${DEBIAN_PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: missing Debian packages (run as root): ${missing[*]}" >&2
    exit 1
  fi
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Python venv for the register generator (PeakRDL) and the sweep driver (Dask distributed;
# dask-jobqueue for Slurm clusters), made with Debian's interpreter so that it also sees
# Debian's matplotlib and numpy (nothing here may pull in another numpy).
venv="$here/.venv"
PEAKRDL_PACKAGES=(peakrdl==1.5.0 peakrdl-cheader==1.1.0 peakrdl-markdown==1.0.3)
SWEEP_PACKAGES=("dask[distributed]==2026.11.0" distributed==2026.11.0 dask-jobqueue==0.9.0)
stamp="$venv/.setup-stamp"
want="${PEAKRDL_PACKAGES[*]} ${SWEEP_PACKAGES[*]}"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: creating Python venv in $venv"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check "${PEAKRDL_PACKAGES[@]}" \
    "${SWEEP_PACKAGES[@]}"
  echo "$want" >"$stamp"
fi
echo "setup: done"
