#!/usr/bin/env bash
# The fault experiment (docs/faults.md): 10 agents on a circle of radius 10 m swapping, MADER
# mode against robust mode, under constant delays of 0-300 ms on the messages between agents
# (RMADER's set-up, delta_DC = delay + 75 ms), then loss, jitter, duplication and reordering,
# a partition of half the swarm, a crash and restart, clock offsets and hostile input.
# Each cell's row goes to OUT/LABEL.row; docs/faults.md is then written from every row in OUT,
# so the sweep can be run in parts (--only) and assembled; then OUT/plots/faults_delay.png, the
# collision-free runs against delay per mode (docs/plots.md).
#   faults.sh [--runs K] [--full] [--only REGEX] [--out DIR] [--doc FILE] [--list]
#     --runs K   runs per cell (default 10); --full: 100
#     --only RE  run only the cells whose label matches the extended regex RE
#     --list     print the cells and their swap.sh arguments, run nothing
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs=10 only="" out="out/faults" doc="docs/faults.md" list=0
while (($#)); do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --full) runs=100; shift ;;
    --only) only="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --doc) doc="$2"; shift 2 ;;
    --list) list=1; shift ;;
    -h|--help) sed -n '2,12p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
    *) echo "faults.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "faults.sh: --runs must be a positive integer" >&2; exit 2; }
cd "$root"

# Every cell at rate 1 (pinned: the figures of docs/faults.md were made so).
base="--agents 10 --formation circle --radius 10 --seed {run} --timeout 60 --rate 1"
cells=()
for d in 0 50 100 200 300; do
  cells+=("delay${d}-mader|$base --mode mader --delay-ms $d")
  cells+=("delay${d}-robust|$base --mode robust --delay-ms $d")
done
for m in mader robust; do
  cells+=("loss10-$m|$base --mode $m --loss 0.1")
  cells+=("loss30-$m|$base --mode $m --loss 0.3")
  cells+=("jitter-$m|$base --mode $m --delay-ms 50 --jitter-ms 50 --delta-dc-ms 175")
  cells+=("dup-reorder-$m|$base --mode $m --dup 0.2 --fault reorder=0.2:30ms --delta-dc-ms 105")
  cells+=("partition-$m|$base --mode $m --partition 0,1,2,3,4@3-5")
  cells+=("crash-$m|$base --mode $m --kill 3@4 --restart 3@7")
  cells+=("clock50-$m|$base --mode $m --clock-offset-ms 0=50 --clock-offset-ms 2=-50 --clock-offset-ms 4=50 --clock-offset-ms 6=-50 --clock-offset-ms 8=50 --delta-dc-ms 175")
  cells+=("hostile-$m|$base --mode $m --hostile")
done
# Loss without the agents' republishing of their last messages (every 100 ms by default).
cells+=("loss30-robust-norepublish|$base --mode robust --loss 0.3 --republish-ms 0")
# Robust mode without the acknowledged commit (the delay check alone, as in RMADER).
cells+=("partition-robust-noack|$base --mode robust --partition 0,1,2,3,4@3-5 --no-ack")
cells+=("delay300-robust-noack|$base --mode robust --delay-ms 300 --no-ack")
# A 4 s partition of 2 of 4 agents crossing between two trefoils (circle4.yaml): commits held
# back while obstacles move (robust mode's emergency commits).
for m in mader robust; do
  cells+=("partition-obstacles-$m|--scenario launch-scripts/scenarios/circle4.yaml --fault-seed {run} --timeout 60 --rate 1 --mode $m --partition 0,1@0.5-4.5")
done
# The same faults through the kernel (network namespaces, iptables NFQUEUE, mader-netq; root).
for m in mader robust; do
  cells+=("netns-delay100-$m|$base --mode $m --netns --delay-ms 100")
  cells+=("netns-loss10-$m|$base --mode $m --netns --loss 0.1")
done

if ((list)); then
  for c in "${cells[@]}"; do echo "${c%%|*}: ${c#*|}"; done
  exit 0
fi
bash "$root/launch-scripts/build.sh" >/dev/null
mkdir -p "$out"
for cell in "${cells[@]}"; do
  label="${cell%%|*}" args="${cell#*|}"
  [[ -z "$only" || "$label" =~ $only ]] || continue
  # shellcheck disable=SC2086  # the arguments are words
  bash launch-scripts/sweep.sh --runs "$runs" --out "$out/$label" --label "$label" --faults -- $args \
    > "$out/$label.row"
  echo "bash launch-scripts/sweep.sh --runs $runs --out $out/$label --label $label --faults -- $args" \
    > "$out/$label.cmd"
  cat "$out/$label.row"
done

# The document, from every cell that has a row, in the order above.
{
  echo "# Fault experiments"
  echo
  echo "Made by \`bash launch-scripts/faults.sh\` ($(nproc) cores, every agent its own process over"
  echo "Cyclone DDS on loopback, faults injected by the transport shim of broker-free/ on the"
  echo "messages between agents). Set-up as RMADER's: 10 agents on a circle of radius 10 m, each"
  echo "flying to the antipodal point; in run k the seed is k. In robust mode delta_DC is the delay"
  echo "plus 75 ms unless the cell says otherwise; the partition-obstacles cells are the 4 agents"
  echo "and 2 trefoils of launch-scripts/scenarios/circle4.yaml instead. How the modes and faults"
  echo "work, and what the figures mean: docs/faults-design.md."
  echo
  "$root/build/monitor/mader-summary" --header --faults
  for cell in "${cells[@]}"; do
    label="${cell%%|*}"
    [[ -f "$out/$label.row" ]] && cat "$out/$label.row"
  done
  echo
  echo "Anchors (RMADER, 10 agents, 10 m circle, delays 0-300 ms): 100% collision-free trajectories"
  echo "for RMADER against 77-97% for MADER and 38-53% for EGO-Swarm."
  echo
  echo "Commands (one per cell):"
  echo
  echo '```'
  for cell in "${cells[@]}"; do
    label="${cell%%|*}"
    [[ -f "$out/$label.cmd" ]] && cat "$out/$label.cmd"
  done
  echo '```'
} > "$doc"
echo "wrote $doc"
# The collision-free runs against delay per mode (docs/plots.md): OUT/plots/faults_delay.png.
if compgen -G "$out/delay*-*/run*/report.json" >/dev/null; then
  bash "$root/launch-scripts/plots.sh" --faults "$out" || echo "faults.sh: the delay figure failed" >&2
fi
