#!/usr/bin/env bash
# Regenerates every generated file from its source of truth. With --check, regenerates
# into a scratch folder and fails when a committed file differs (drift).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
echo "regen: nothing to generate yet"
