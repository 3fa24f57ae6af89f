#!/usr/bin/env bash
# Configures (once) and builds the project into build/ (Release, incremental).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/launch-scripts/deps.sh"
jobs="$(nproc 2>/dev/null || echo 2)"
if [[ ! -f "$root/build/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$root/build" -j "$jobs"
