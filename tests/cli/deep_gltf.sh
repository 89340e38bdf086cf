#!/bin/sh
# deep_gltf.sh OUT DEPTH: writes a glTF whose "extras" nest arrays DEPTH deep; OUT ending in
# .glb gives a glb container (one JSON chunk), anything else .gltf text.
set -eu
out=$1
depth=$2
open=$(printf "%${depth}s" '' | tr ' ' '[')
close=$(printf "%${depth}s" '' | tr ' ' ']')
json="{\"asset\":{\"version\":\"2.0\"},\"extras\":${open}${close}}"
case $out in
*.glb)
  while [ $((${#json} % 4)) -ne 0 ]; do json="$json "; done
  u32() { # little-endian 32-bit
    for shift in 0 8 16 24; do
      printf "\\$(printf '%03o' $((($1 >> shift) & 255)))"
    done
  }
  {
    printf 'glTF'
    u32 2
    u32 $((12 + 8 + ${#json}))
    u32 ${#json}
    printf 'JSON'
    printf '%s' "$json"
  } >"$out"
  ;;
*) printf '%s' "$json" >"$out" ;;
esac
