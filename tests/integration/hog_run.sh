#!/usr/bin/env bash
# A swap among pillars and moving obstacles at rate 1 with a CPU hog beside the agents: two
# busy loops, one per core, for the whole run, so that every agent is starved and its plans
# come late or not at all (ctest; docs/safety.md). Passes when the monitor's dense check finds
# no collision and no agent outside the workspace; goals may be missed when starved.
#   hog_run.sh OUT
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="${1:-}"
[[ -n "$out" ]] || { echo "usage: hog_run.sh OUT" >&2; exit 2; }
rm -rf "$out"
mkdir -p "$out"
hogs=()
stop_hogs() {
  for p in ${hogs[@]+"${hogs[@]}"}; do kill "$p" 2>/dev/null || true; done
  for p in ${hogs[@]+"${hogs[@]}"}; do wait "$p" 2>/dev/null || true; done
  hogs=()
}
trap stop_hogs EXIT
trap 'exit 130' INT TERM
# Bounded: each loop ends by itself after 300 s even if this script is killed with -9.
for _ in 1 2; do
  timeout 300 bash -c 'while :; do :; done' &
  hogs+=($!)
done
rc=0
bash "$root/launch-scripts/swap.sh" --agents 6 --formation circle --radius 5 --obstacles 4 --static 2 \
  --seed 5 --timeout 60 --rate 1 --out "$out/run" > "$out/run.log" 2>&1 || rc=$?
tail -30 "$out/run.log"
stop_hogs
[[ -f "$out/run/report.json" ]] || { echo "hog_run.sh: FAILED: no report (swap.sh exit $rc)" >&2; exit 1; }
# A number from report.json (indented, one key per line): the largest value of KEY.
max_of() { { grep -o "\"$1\": [-0-9.e+]*" "$out/run/report.json" || true; } | awk '{ if ($2 > m || NR == 1) m = $2 } END { print m + 0 }'; }
events=$(max_of collision_events) ws=$(max_of violations)
escapes=$(max_of escape_committed) share=$(max_of share_median)
echo "hog: collision events $events, workspace violations $ws, escapes committed $escapes, median CPU share $share (swap.sh exit $rc)"
grep -E "^(swarm|outcomes|STARVED|not starved)" "$out/run.log" 2>/dev/null || true
[[ "$events" == 0 && "$ws" == 0 ]] || { echo "hog_run.sh: FAILED" >&2; exit 1; }
