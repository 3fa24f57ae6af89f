#!/usr/bin/env bash
# The swap figures: the paper's 8-agent square, a 10-agent circle of radius 10 m, and the same
# circle with 10 dynamic obstacles, K runs each (default 10); writes docs/swaps.md with the table
# and the commands that made it.
#   swaps.sh [--runs K] [--out DIR] [--doc FILE] [--rate r]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs=10 out="$root/out/swaps" doc="$root/docs/swaps.md" rate=1
while (($#)); do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --doc) doc="$2"; shift 2 ;;
    --rate) rate="$2"; shift 2 ;;
    -h|--help) sed -n '2,5p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
    *) echo "swaps.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "swaps.sh: --runs must be a positive integer" >&2; exit 2; }
bash "$root/launch-scripts/build.sh" >/dev/null
sc="launch-scripts/scenarios"
cells=(
  "square8|--scenario $sc/square8.yaml --rate $rate"
  "circle10|--scenario $sc/circle10.yaml --rate $rate"
  "circle10+10dyn|--agents 10 --formation circle --radius 10 --obstacles 10 --seed {run} --timeout 120 --rate $rate"
)
rows=() cmds=()
cd "$root"
for cell in "${cells[@]}"; do
  label="${cell%%|*}" args="${cell#*|}"
  # shellcheck disable=SC2086  # the arguments are words
  row=$(bash launch-scripts/sweep.sh --runs "$runs" --out "$out/$label" --label "$label" -- $args)
  rows+=("$row")
  cmds+=("bash launch-scripts/sweep.sh --runs $runs --out $out/$label --label $label -- $args")
  echo "$row"
done
{
  echo "# Swap figures"
  echo
  echo "Made by \`bash launch-scripts/swaps.sh --runs $runs\` on $(date -u +%Y-%m-%d) ($(nproc) cores,"
  echo "every agent its own process over Cyclone DDS on loopback, simulation rate $rate)."
  echo "Each cell is $runs runs; in the last cell the seed (and so the obstacles) is the run number."
  echo "Completion is the time when the last agent is at its goal and at rest; distance is the sum"
  echo "over agents; compute is one replanning iteration (search + optimization + check), over"
  echo "every iteration of every run; commit rate is committed / all iterations."
  echo
  "$root/build/monitor/mader-summary" --header --label x "$out/${cells[0]%%|*}/run1" | head -2
  printf '%s\n' "${rows[@]}"
  echo
  echo "The paper's Table IV (MADER, 8-agent square, half-extent 0.15 m, v_max 1.7 m/s,"
  echo "a_max 6.2 m/s²): total time 10.262 s, total flight distance 82.487 m."
  echo
  echo "Commands:"
  echo
  echo '```'
  printf '%s\n' "${cmds[@]}"
  echo '```'
} > "$doc"
echo "wrote $doc"
