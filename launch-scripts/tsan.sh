#!/usr/bin/env bash
# The agent's threads under ThreadSanitizer: builds the agent tests with -fsanitize=thread into
# build-tsan/ and runs them (agent_node_test runs whole agents, their receiving, state and
# replanning threads live, on the in-memory transport). Exits non-zero on any report.
#   tsan.sh [gtest filter]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/launch-scripts/deps.sh"
dir="$root/build-tsan"
if [[ ! -f "$dir/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMADER_SANITIZE=thread
fi
tests=(agent_node_test inbox_test commit_controller_test recovery_test)
cmake --build "$dir" -j "$(nproc 2>/dev/null || echo 2)" --target "${tests[@]}"
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ${TSAN_OPTIONS:-}"
for t in "${tests[@]}"; do
  echo "tsan: $t"
  "$dir/tests/$t" --gtest_filter="${1:-*}"
done
echo "tsan: no reports"
