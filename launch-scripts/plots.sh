#!/usr/bin/env bash
# The figures of a run or a sweep (docs/plots.md): mader-plots writes the numbers as JSON (and a
# run's run.mcap), launch-scripts/plots.py draws them with Debian's python3-matplotlib.
#   plots.sh OUT              OUT/plots/{series.json,topview,separation,speed,compute}.png
#                             and OUT/run.mcap, from OUT/run.jsonl
#   plots.sh --faults DIR     DIR/plots/faults_delay.{json,png}, from a faults.sh output folder
#   plots.sh --corridor DIR   DIR/plots/corridor_speed.json and corridor_speed_<cell>.png, from a
#                             paper.sh output folder
# Exits 0 when every figure was written, 1 when something could not be, 2 on a bad command line.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${MADER_PLOTS:-$root/build/monitor/mader-plots}"
py=/usr/bin/python3  # Debian's, with python3-matplotlib (not a python3 that PATH may find first)
usage() { sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
mode=run dir=""
case "${1:-}" in
  --faults) mode=faults; dir="${2:-}" ;;
  --corridor) mode=corridor; dir="${2:-}" ;;
  -h|--help|"") usage ;;
  -*) echo "plots.sh: unknown argument $1" >&2; usage ;;
  *) dir="$1" ;;
esac
[[ -n "$dir" ]] || usage
[[ -d "$dir" ]] || { echo "plots.sh: $dir is not a folder" >&2; exit 1; }
if [[ ! -x "$bin" ]]; then
  [[ -f "$root/build/CMakeCache.txt" ]] || { echo "plots.sh: no $bin (build the project first)" >&2; exit 1; }
  cmake --build "$root/build" --target mader-plots >/dev/null
fi
"$py" -c 'import matplotlib' 2>/dev/null ||
  { echo "plots.sh: $py has no matplotlib (apt-get install python3-matplotlib; launch-scripts/deps.sh)" >&2; exit 1; }
case "$mode" in
  run)
    "$bin" "$dir"
    "$py" "$root/launch-scripts/plots.py" run "$dir/plots/series.json" "$dir/plots" ;;
  faults)
    "$bin" --faults-sweep "$dir"
    "$py" "$root/launch-scripts/plots.py" faults "$dir/plots/faults_delay.json" "$dir/plots" ;;
  corridor)
    "$bin" --corridor-sweep "$dir"
    "$py" "$root/launch-scripts/plots.py" corridor "$dir/plots/corridor_speed.json" "$dir/plots" ;;
esac
