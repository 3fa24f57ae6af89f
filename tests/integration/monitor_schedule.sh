#!/usr/bin/env bash
# mader-monitor's kill and restart schedule (ctest): the schedule swap.sh hands it, by which it
# counts the collisions involving a dead agent apart (docs/faults-design.md), is refused with
# exit 2 and a message, before the monitor writes anything, when it cannot be.
#   monitor_schedule.sh MADER_MONITOR SCRATCH_DIR
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
monitor="${1:-}" dir="${2:-}"
[[ -x "$monitor" && -n "$dir" ]] || { echo "usage: monitor_schedule.sh MADER_MONITOR SCRATCH_DIR" >&2; exit 2; }
rm -rf "$dir"
mkdir -p "$dir"
fails=0
fail() { echo "monitor_schedule.sh: FAILED: $*" >&2; fails=$((fails + 1)); }
sc="$root/launch-scripts/scenarios/circle4.yaml"
mon() {  # mon NEEDLE ARGS...
  local needle="$1"; shift
  local err rc
  err="$(timeout 20 "$monitor" --scenario "$sc" --out "$dir/mon" "$@" 2>&1 >/dev/null)"
  rc=$?
  [[ $rc -eq 2 && "$err" == *"$needle"* ]] || fail "mader-monitor $* exited $rc (expected 2, '$needle'): $err"
}
mon "expected ID@T" --kill 3@x
mon "expected ID@T" --restart -1@4
mon "restarted at 2 while alive" --kill 3@5 --restart 3@2
mon "killed at 6 while dead" --kill 1@5 --kill 1@6
mon "no agent 30 in the scenario" --kill 30@5
[[ ! -e "$dir/mon" ]] || fail "a refused monitor wrote $dir/mon"
if ((fails)); then echo "monitor_schedule.sh: $fails failed" >&2; exit 1; fi
echo "monitor_schedule.sh: passed"
