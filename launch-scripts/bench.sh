#!/usr/bin/env bash
# Builds and runs the planning benchmark; arguments go to mader-bench (see --help).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/launch-scripts/build.sh" >/dev/null
exec "$root/build/bench/mader-bench" "$@"
