#!/usr/bin/env bash
# The safety cells (docs/safety.md): agents among pillars and moving obstacles, at rate 1 (on a
# small machine the agents are starved of CPU there) and at lower rates, and the free-space
# swaps; each run checked by the monitor's dense sampling (collisions, workspace violations).
#   safety.sh --runs K --out DIR [--cells a,b] [--list]
# Resumable: a run whose report.json exists is kept, so a sweep can be continued later with the
# same arguments. Each run of a cell has its own seed (the run number) where the world is drawn.
# Prints one row per cell (mader-summary) and the commands.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
sc="$root/launch-scripts/scenarios"
runs=10 out="" only=""
cells=(
  "clutter12-r1|--agents 12 --formation circle --radius 8 --obstacles 12 --static 8 --seed {run} --timeout 120 --rate 1"
  "clutter12-default|--agents 12 --formation circle --radius 8 --obstacles 12 --static 8 --seed {run} --timeout 90"
  "sphere16-r1|--agents 16 --formation sphere --radius 6 --obstacles 6 --seed {run} --timeout 120 --rate 1"
  "sphere16-r0.5|--agents 16 --formation sphere --radius 6 --obstacles 6 --seed {run} --timeout 90 --rate 0.5"
  "demo-r1|--scenario $sc/demo.yaml --rate 1"
  "square8-r1|--scenario $sc/square8.yaml --rate 1"
  "circle10-r1|--scenario $sc/circle10.yaml --rate 1"
)
list=0
while (($#)); do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --cells) only="$2"; shift 2 ;;
    --list) list=1; shift ;;
    -h|--help) sed -n '2,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
    *) echo "safety.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
if ((list)); then
  for c in "${cells[@]}"; do echo "${c%%|*}: swap.sh ${c#*|}"; done
  exit 0
fi
[[ -n "$out" && "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "usage: safety.sh --runs K --out DIR [--cells a,b]" >&2; exit 2; }
bash "$root/launch-scripts/build.sh" >/dev/null
mkdir -p "$out"
"$root/build/monitor/mader-summary" --safety --header
for c in "${cells[@]}"; do
  label="${c%%|*}" args="${c#*|}"
  if [[ -n "$only" && ",$only," != *",$label,"* ]]; then continue; fi
  dirs=()
  for ((i = 1; i <= runs; i++)); do
    d="$out/$label/run$i"
    dirs+=("$d")
    [[ -f "$d/report.json" ]] && continue
    rm -rf "$d"
    mkdir -p "$d"
    # shellcheck disable=SC2086
    a=(${args//\{run\}/$i})
    if bash "$root/launch-scripts/swap.sh" "${a[@]}" --out "$d" > "$d.log" 2>&1; then s=ok; else s=FAILED; fi
    echo "$label run $i: $s ($(grep -E '^end:' "$d.log" | head -1))" >&2
  done
  done_dirs=()
  for d in "${dirs[@]}"; do [[ -f "$d/report.json" ]] && done_dirs+=("$d"); done
  ((${#done_dirs[@]})) && "$root/build/monitor/mader-summary" --safety --label "$label" "${done_dirs[@]}"
  echo "  bash launch-scripts/safety.sh --runs $runs --out $out --cells $label   # swap.sh $args"
done
