#!/usr/bin/env bash
# The chaos sweep (docs/chaos.md): K runs of 10 agents on a circle of radius 10 m in robust mode,
# each under a mix of faults drawn for it from a seeded generator (launch-scripts/chaos.py: run
# k's mix is a function of the seed and k alone): delay, jitter, loss, duplication, reordering,
# partitions, kills and restarts, clock offsets, hostile input, dynamic obstacles. One delta_DC
# for the whole sweep, from the bounds of the draws. Each run's world is also run once without
# faults (cached per world in OUT/base/) for its travel time. Resumable: a run (or a fault-free
# world) whose result is in OUT is not run again. Then the document.
#   chaos.sh --runs K --seed S [--out DIR] [--doc FILE] [--only N,M] [--list]
#     --runs K    runs 1..K (K >= 1)
#     --seed S    the sweep's seed (an integer >= 0)
#     --out DIR   where the runs go (default out/chaos-S)
#     --doc FILE  the document (default docs/chaos.md), from every finished run of 1..K
#     --only N,M  run only these runs (the document still covers 1..K)
#     --list      print each run's world, mix and swap.sh arguments, and run nothing
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs="" seed="" out="" doc="docs/chaos.md" only="" list=0
die() { echo "chaos.sh: $*" >&2; exit 2; }
need() { [[ $# -ge 2 && -n "$2" && "$2" != --* ]] || die "$1 needs a value"; }
while (($#)); do
  case "$1" in
    --runs) need "$@"; runs="$2"; shift 2 ;;
    --seed) need "$@"; seed="$2"; shift 2 ;;
    --out) need "$@"; out="$2"; shift 2 ;;
    --doc) need "$@"; doc="$2"; shift 2 ;;
    --only) need "$@"; only="$2"; shift 2 ;;
    --list) list=1; shift ;;
    -h|--help) sed -n '2,16p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
    *) die "unknown argument $1" ;;
  esac
done
[[ -n "$runs" ]] || die "--runs K is required"
[[ "$runs" =~ ^[1-9][0-9]{0,5}$ ]] || die "--runs must be a positive integer, got '$runs'"
[[ -n "$seed" ]] || die "--seed S is required"
[[ "$seed" =~ ^[0-9]{1,18}$ ]] || die "--seed must be a non-negative integer, got '$seed'"
command -v python3 >/dev/null || die "needs python3"
py="$root/launch-scripts/chaos.py"
# The runs' lines: "run K|WORLD|MIX|SWAP ARGS" (chaos.py checks --only's numbers).
lines="$(python3 "$py" list "$seed" "$runs" ${only:+"$only"})" || exit 2
if ((list)); then
  echo "delta_DC $(python3 "$py" delta-dc) ms for every run"
  printf '%s\n' "$lines"
  exit 0
fi
cd "$root"
out="${out:-out/chaos-$seed}"
mkdir -p "$out/base"

# The swap running now, stopped (by its PID) when this script is interrupted; swap.sh's own
# trap stops its processes.
child=""
on_signal() {
  echo "chaos.sh: interrupted" >&2
  if [[ -n "$child" ]]; then
    kill -TERM "$child" 2>/dev/null || true
    wait "$child" 2>/dev/null || true
  fi
  exit 130
}
trap on_signal INT TERM

# run_once DIR ARGS: swap.sh ARGS --out DIR, unless DIR has the result of those ARGS. DIR/args.txt
# (the arguments) is written once the run is over, so an interrupted run is run again.
run_once() {
  local d="$1" args="$2" rc=0
  if [[ -f "$d/report.json" && -f "$d/args.txt" && "$(cat "$d/args.txt")" == "$args" ]]; then
    echo "chaos.sh: $d: done before" >&2
    return 0
  fi
  # Built once, when something is to run.
  [[ -x build/monitor/mader-monitor && -x build/agent/mader-agent ]] || bash launch-scripts/build.sh >/dev/null
  rm -rf "$d"
  mkdir -p "$d"
  # shellcheck disable=SC2086  # the arguments are words
  bash launch-scripts/swap.sh $args --out "$d" > "$d.log" 2>&1 &
  child=$!
  wait "$child" || rc=$?
  child=""
  ((rc == 130 || rc > 128)) && { echo "chaos.sh: $d: swap.sh was stopped ($rc)" >&2; return 0; }
  if [[ -f "$d/report.json" ]]; then
    echo "$args" > "$d/args.txt"
  else
    echo "chaos.sh: $d: no report.json (swap.sh exited $rc; see $d.log)" >&2
  fi
  echo "chaos.sh: $d: exit $rc ($(grep -E '^end:' "$d.log" | head -1))" >&2
}

while IFS='|' read -r name w mix args; do
  k="${name#run }"
  # The world without faults: the run's arguments up to the first fault flag.
  base_args="${args%% --fault-seed *}"
  run_once "$out/base/$w" "$base_args"
  echo "chaos.sh: run $k: $mix" >&2
  run_once "$out/run$k" "$args"
done <<<"$lines"

cmd="bash launch-scripts/chaos.sh --runs $runs --seed $seed"
mkdir -p "$(dirname "$doc")"
python3 "$py" doc "$seed" "$runs" "$out" "$cmd" > "$doc"
echo "wrote $doc"
