#!/usr/bin/env bash
# The test command: installs missing packages (as root), builds into build/ and runs ctest.
# Exits non-zero on any failure. Extra arguments go to ctest (for example -R basis).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/launch-scripts/build.sh"
cd "$root/build"
ctest --output-on-failure -j 2 "$@"
