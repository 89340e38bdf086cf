#!/bin/sh
# install_check.sh BUILD_DIR SOURCE_DIR PREFIX
# Installs the build into PREFIX (emptied first) and fails when an installed file names the
# build tree or the source tree (the package must be relocatable and self-contained), or when
# a file the package promises is missing.
set -u
build=$1
source=$2
prefix=$3
rm -rf "$prefix"
cmake --install "$build" --prefix "$prefix" > "$prefix.log" 2>&1 || {
  cat "$prefix.log"
  echo "install_check: cmake --install failed" >&2
  exit 1
}
fail=0
for f in lib/cmake/grugsim/grugsimConfig.cmake lib/cmake/grugsim/grugsimConfigVersion.cmake \
  lib/cmake/grugsim/grugsimTargets.cmake include/grugsim/tlm/router.h \
  include/grugsim/models/grug/grug_unit.h include/grugsim/models/grug/generated/grug_regs.h \
  include/grugsim/firmware/include/generated/grug_regs.h bin/grugsim \
  share/grugsim/scenes/stanford_bunny.glb share/grugsim/scenes/views.json \
  share/grugsim/firmware/frame/frame.elf share/grugsim/firmware/runtime/link.ld \
  share/grugsim/firmware/riscv32-toolchain.cmake; do
  if [ ! -s "$prefix/$f" ]; then
    echo "install_check: $f is not installed" >&2
    fail=1
  fi
done
# Every installed file, binaries included (-a): no path of the build or the source tree.
refs=$(grep -rlaF -e "$build" -e "$source" "$prefix")
if [ -n "$refs" ]; then
  echo "install_check: these installed files name the build or source tree:" >&2
  printf '%s\n' "$refs" >&2
  fail=1
fi
[ $fail -eq 0 ] && echo "install_check: $(find "$prefix" -type f | wc -l) files installed, none naming the build or source tree"
exit $fail
