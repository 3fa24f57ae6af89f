#!/usr/bin/env bash
# Runs one swap cell several times and prints its aggregate row.
#   sweep.sh --runs K --out DIR --label L [--faults] -- <swap.sh arguments without --out>
# --faults: the row has the fault experiments' columns (mader-summary --faults).
# A literal {run} in the swap arguments is replaced by the run number (for example --seed {run}).
# Without --rate among them every run is at rate 1 (swap.sh's default rule is not applied: the
# runs of a cell, and the figures made with this script, keep one rate whatever the machine).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs=10 out="" label="cell" faults=()
while (($#)); do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --label) label="$2"; shift 2 ;;
    --faults) faults=(--faults); shift ;;
    --) shift; break ;;
    *) echo "sweep.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n "$out" && "$runs" =~ ^[0-9]+$ ]] || { echo "usage: sweep.sh --runs K --out DIR --label L -- swap args" >&2; exit 2; }
mkdir -p "$out"
rate=(--rate 1)
for a in "$@"; do [[ "$a" == --rate ]] && rate=(); done
dirs=()
for ((i = 1; i <= runs; i++)); do
  d="$out/run$i"
  rm -rf "$d"
  args=("${@//\{run\}/$i}")
  mkdir -p "$d"
  if bash "$root/launch-scripts/swap.sh" "${args[@]}" ${rate[@]+"${rate[@]}"} --out "$d" > "$d.log" 2>&1; then s=ok; else s=FAILED; fi
  echo "$label run $i: $s ($(grep -E '^end:' "$d.log" | head -1))" >&2
  dirs+=("$d")
done
"$root/build/monitor/mader-summary" ${faults[@]+"${faults[@]}"} --label "$label" "${dirs[@]}"
