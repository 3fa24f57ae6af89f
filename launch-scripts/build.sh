#!/usr/bin/env bash
# Configures (once) and builds the project into build/ ($MADER_BUILD_DIR when set; Release,
# incremental).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${MADER_BUILD_DIR:-$root/build}"
bash "$root/launch-scripts/deps.sh"
jobs="$(nproc 2>/dev/null || echo 2)"
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" -j "$jobs"
