#!/usr/bin/env bash
# Two checkouts side by side: the same cells, run after run alternating between them (so both
# see the same machine), one aggregate row per cell and checkout (mader-summary).
#   compare.sh --other DIR [--runs K] [--first N] [--out DIR] [--cells a,b,...]
# DIR is another checkout of the project, built (DIR/build). Cells: square8, circle10,
# circle10dyn (10 random trefoils, seed = run), crash-robust, loss30-robust, partition-robust
# (the robust-mode fault cells of faults.sh, seed = run). --first N runs N..K only, keeping the
# earlier runs in OUT (to add runs to a comparison).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
other="" runs=3 first=1 out="$root/out/compare" only=""
while (($#)); do
  case "$1" in
    --other) other="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --first) first="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --cells) only="$2"; shift 2 ;;
    -h|--help) sed -n '2,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
    *) echo "compare.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n "$other" && -x "$other/build/agent/mader-agent" ]] || { echo "compare.sh: --other must be a built checkout" >&2; exit 2; }
[[ "$runs" =~ ^[1-9][0-9]*$ && "$first" =~ ^[1-9][0-9]*$ ]] || { echo "compare.sh: --runs and --first must be positive integers" >&2; exit 2; }
other="$(cd "$other" && pwd)"
bash "$root/launch-scripts/build.sh" >/dev/null
sc="launch-scripts/scenarios"
# Every cell at rate 1 (pinned, as the published comparison was made; both checkouts accept it).
base="--agents 10 --formation circle --radius 10 --seed {run} --timeout 60 --rate 1"
declare -A cells=(
  [square8]="--scenario $sc/square8.yaml --rate 1"
  [circle10]="--scenario $sc/circle10.yaml --rate 1"
  [circle10dyn]="--agents 10 --formation circle --radius 10 --obstacles 10 --seed {run} --timeout 120 --rate 1"
  [crash-robust]="$base --mode robust --kill 3@4 --restart 3@7"
  [loss30-robust]="$base --mode robust --loss 0.3"
  [partition-robust]="$base --mode robust --partition 0,1,2,3,4@3-5"
)
order=(square8 circle10 circle10dyn crash-robust loss30-robust partition-robust)
[[ -n "$only" ]] && IFS=, read -r -a order <<< "$only"
summary="$root/build/monitor/mader-summary"
rows=() head_dir=""
for label in "${order[@]}"; do
  [[ -n "${cells[$label]:-}" ]] || { echo "compare.sh: unknown cell $label" >&2; exit 2; }
  for tree in this other; do mkdir -p "$out/$tree/$label"; done
  for ((i = first; i <= runs; i++)); do
    for tree in other this; do
      dir="$root"; [[ $tree == other ]] && dir="$other"
      d="$out/$tree/$label/run$i"
      rm -rf "$d"; mkdir -p "$d"
      args="${cells[$label]//\{run\}/$i}"
      # shellcheck disable=SC2086  # the arguments are words
      (cd "$dir" && bash launch-scripts/swap.sh $args --out "$d" > "$d.log" 2>&1) && s=ok || s=FAILED
      echo "$label $tree run $i: $s ($(grep -E '^end:' "$d.log" | head -1))" >&2
    done
  done
  [[ -n "$head_dir" ]] || head_dir="$out/this/$label/run$first"
  for tree in other this; do
    for cols in "" --faults; do
      # shellcheck disable=SC2086
      rows+=("$cols|$("$summary" $cols --label "$label-$tree" "$out/$tree/$label"/run*/ | tail -1)")
    done
  done
done
for cols in "" --faults; do
  echo
  # shellcheck disable=SC2086
  "$summary" $cols --header --label x "$head_dir" | head -2
  for r in "${rows[@]}"; do [[ "${r%%|*}" == "$cols" ]] && echo "${r#*|}"; done
done
