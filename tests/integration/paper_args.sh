#!/usr/bin/env bash
# paper.sh (ctest) without running a swap: --list names every cell and flags missing scenario
# files; bad arguments exit 2 with a message before anything starts; and a cell whose runs all
# have a report is not run again: its row and docs/paper.md are made from those reports.
#   paper_args.sh SCRATCH_DIR
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
paper="$root/launch-scripts/paper.sh"
dir="${1:-}"
[[ -n "$dir" ]] || { echo "usage: paper_args.sh SCRATCH_DIR" >&2; exit 2; }
rm -rf "$dir"
mkdir -p "$dir"
fails=0
fail() { echo "paper_args.sh: FAILED: $*" >&2; fails=$((fails + 1)); }

# --list: 30 corridor cells (15 with four intervals, 15 with six), 6 forest swaps, square8 and
# demo-seeds.
list="$(bash "$paper" --list)" || fail "--list exited $?"
[[ "$(wc -l <<<"$list")" == 38 ]] || fail "--list has $(wc -l <<<"$list") cells"
for c in corridor50-minvo corridor250-bspline corridor150-bernstein circle8 sphere32 square8 demo-seeds; do
  grep -q "^$c: swap.sh --scenario " <<<"$list" || fail "--list lacks $c"
done
grep -q "^corridor100-bernstein: .*paper_corridor100.yaml --seed {seed} --config .*/config/bernstein.yaml" <<<"$list" ||
  fail "corridor100-bernstein: $(grep corridor100-bernstein <<<"$list")"
grep -q "^corridor100-bernstein6: .*paper_corridor100.yaml --seed {seed} --config .*/config/bernstein6.yaml" <<<"$list" ||
  fail "corridor100-bernstein6: $(grep corridor100-bernstein6 <<<"$list")"
grep -q "^square8: swap.sh --scenario launch-scripts/scenarios/square8.yaml$" <<<"$list" || fail "square8: $(grep square8 <<<"$list")"
# Missing scenario files are flagged; present ones are not.
mkdir -p "$dir/worlds"
list="$(bash "$paper" --list --scenario-dir "$dir/worlds")"
[[ "$(grep -c "(missing: " <<<"$list")" == 36 ]] || fail "missing flags: $(grep -c "(missing: " <<<"$list")"
: > "$dir/worlds/paper_sphere8.yaml"
list="$(bash "$paper" --list --scenario-dir "$dir/worlds")"
grep -q "^sphere8: .*missing" <<<"$list" && fail "sphere8 is there but flagged"
grep -q "^sphere16: .*missing" <<<"$list" || fail "sphere16 is not there but not flagged"

# expect NEEDLE ARGS...: paper.sh ARGS exits 2 and says NEEDLE.
expect() {
  local needle="$1"; shift
  local err rc
  err="$(timeout 20 bash "$paper" "$@" 2>&1 >/dev/null)"
  rc=$?
  [[ $rc -eq 2 && "$err" == *"$needle"* ]] || fail "'$*' exited $rc (expected 2, '$needle'): $err"
}
expect "--runs K is required" --out "$dir/o"
expect "--runs must be" --runs 0 --out "$dir/o"
expect "--runs must be" --runs 2x --out "$dir/o"
expect "--out DIR is required" --runs 2
expect "no cell 'nope'" --runs 1 --out "$dir/o" --only square8,nope
expect "--seed-base must be" --runs 1 --out "$dir/o" --seed-base -3
expect "unknown argument --frobnicate" --frobnicate
expect "--only needs a value" --runs 1 --out "$dir/o" --only
expect "is not a folder" --runs 1 --out "$dir/o" --scenario-dir "$dir/none"
expect "scenario files missing" --runs 1 --out "$dir/o" --only circle8,square8 --scenario-dir "$dir/worlds"
[[ ! -e "$dir/o" ]] || fail "a rejected command made its output folder"

# Resumed: square8's two runs have reports (hand-written), so nothing runs; the row and the
# document come from them.
for i in 1 2; do
  mkdir -p "$dir/out/square8/run$i"
  cat > "$dir/out/square8/run$i/report.json" <<JSON
{"swarm": {"all_reached": true, "completion_time": 1$i, "total_stops": $i, "total_distance": 8$i,
           "first_departure": 0.$i, "last_departure": 2.$i, "first_arrival": $((7 + i))},
 "safety": {"collision_events": 0, "min": {"ratio": 1.$i}, "agent_agent_euclidean": {"ratio": 1.6$i}},
 "agents": [{"reached": true, "mean_velocity": [1, 0, 0]}, {"reached": true, "mean_velocity": [1, 0, 0]}],
 "starved": false, "rate": 1, "end_reason": "all_at_goal"}
JSON
done
start=$(date +%s)
got="$(timeout 120 bash "$paper" --runs 2 --out "$dir/out" --only square8 --doc "$dir/paper.md" 2>"$dir/err")"
rc=$?
[[ $rc -eq 0 ]] || fail "resumed square8 exited $rc: $(cat "$dir/err")"
row="| square8 | 2 | 1 | 0.150 | 2.150 | 8.500 | 11.350 | 11.500 | 81.500 | 1.610 | 1.100 | 2/2 | 2/2 | 0 | 0.550 | 2.468 | 7.975 | 10.262 | 82.487 | 1.577 |"
[[ "$(grep '^| square8' <<<"$got")" == "$row" ]] || fail "row: $got"
[[ ! -e "$dir/out/square8/run1.log" ]] || fail "a run with a report was run again"
grep -qF "$row" "$dir/paper.md" || fail "the document lacks the row"
grep -q "^## Table IV" "$dir/paper.md" && grep -q "paper safety ratio |" "$dir/paper.md" ||
  fail "the document lacks Table IV's header"
grep -q "^bash launch-scripts/paper.sh --runs 2 --out $dir/out --only square8 --seed-base 1$" "$dir/paper.md" ||
  fail "the document lacks the command"
[[ "$(grep -c '^(no runs yet' "$dir/paper.md")" == 3 ]] || fail "the other sections are not marked empty"
echo "resumed in $(( $(date +%s) - start )) s"
((fails == 0)) && echo "paper_args.sh: ok"
exit $((fails > 0))
