#!/usr/bin/env bash
# mader-summary --paper (ctest): the rows of the paper's figures from hand-written report.json
# files with known answers (mean ± sample sd, runs that did not complete left out of the times,
# the minimum safety ratios over the runs), a run without a report or with a broken one counted
# apart (exit 1), the header's columns, --extra, and the command line's errors (exit 2).
#   summary_paper.sh SUMMARY_BIN SCRATCH_DIR
set -uo pipefail
bin="${1:-}" dir="${2:-}"
[[ -x "$bin" && -n "$dir" ]] || { echo "usage: summary_paper.sh SUMMARY_BIN SCRATCH_DIR" >&2; exit 2; }
rm -rf "$dir"
mkdir -p "$dir"
fails=0
fail() { echo "summary_paper.sh: FAILED: $*" >&2; fails=$((fails + 1)); }

# report NAME ALL_REACHED COMPLETION STOPS DISTANCE EVENTS BOX_RATIO EUCLID FIRST_DEP LAST_DEP
#        FIRST_ARR AGENTS_JSON [RATE [END_REASON [STARVED]]]
report() {
  mkdir -p "$dir/$1"
  cat > "$dir/$1/report.json" <<JSON
{"swarm": {"all_reached": $2, "completion_time": $3, "total_stops": $4, "total_distance": $5,
           "first_departure": $9, "last_departure": ${10}, "first_arrival": ${11}},
 "safety": {"collision_events": $6, "min": {"ratio": $7}, "agent_agent_euclidean": {"ratio": $8}},
 "agents": ${12}, "starved": ${15:-false}, "rate": ${13:-1}, "end_reason": "${14:-all_at_goal}"}
JSON
}
one_at() { echo "[{\"reached\": $1, \"mean_velocity\": [$2, 0.1, 0.0]}]"; }
report a true 16 1 75 0 2.5 null 0.5 0.5 16 "$(one_at true 4.0)"
report b true 18 3 76 2 0.8 null 0.4 0.4 18 "$(one_at true 5.0)" 1 all_at_goal true
report c false null 5 60 0 1.9 null 0.6 0.6 null "$(one_at false null)" 0.5 timeout
report cut true 16 1 75 0 2.5 null 0.5 0.5 16 "$(one_at true 4.0)" 1 interrupted
two='[{"reached": true, "mean_velocity": [1, 0, 0]}, {"reached": true, "mean_velocity": [-1, 0, 0]}]'
report d true 10 1 80 0 1.1 1.6 0.5 2.5 8 "$two"
report e true 11 0 84 0 1.2 1.5 0.7 2.3 9 "$two"
mkdir -p "$dir/empty"
mkdir -p "$dir/broken"
echo '{"agents": []}' > "$dir/broken/report.json"

# expect CODE WANT ARGS...: mader-summary ARGS exits CODE and prints WANT (stdout).
expect() {
  local code="$1" want="$2"; shift 2
  local got rc
  got="$("$bin" "$@" 2>"$dir/stderr")"
  rc=$?
  [[ $rc -eq $code ]] || fail "'$*' exited $rc, expected $code: $(cat "$dir/stderr")"
  [[ "$got" == "$want" ]] || fail "'$*':"$'\n'"  got  $got"$'\n'"  want $want"
}
d="$dir"
# Stops 1, 3, 5: 3 ± 2; times 16, 18 (c did not arrive): 17 ± 1.41; vx 4, 5: 4.5 ± 0.71.
expect 0 "| c50 | 3 | 0.5, 1 | 3.00 ± 2.00 | 17.00 ± 1.41 | 4.50 ± 0.71 | 2/3 | 2 | 2/3 | 1 |" \
  --paper corridor --label c50 "$d/a" "$d/b" "$d/c"
# One run: no sd.
expect 0 "| c | 1 | 1 | 1.00 ± - | 16.00 ± - | 4.00 ± - | 1/1 | 0 | 1/1 | 0 |" --paper corridor --label c "$d/a"
# A folder without a report and a broken report are counted apart, and the exit code says so.
# An interrupted run (the monitor writes its report on SIGTERM too) is not a run of the cell.
expect 1 "| c | 1 (+3 without report) | 1 | 1.00 ± - | 16.00 ± - | 4.00 ± - | 1/1 | 0 | 1/1 | 0 |" \
  --paper corridor --label c "$d/a" "$d/empty" "$d/broken" "$d/cut"
grep -q "empty/report.json" "$dir/stderr" && grep -q "broken/report.json" "$dir/stderr" &&
  grep -q "cut/report.json: the run was interrupted" "$dir/stderr" ||
  fail "the bad reports are not named: $(cat "$dir/stderr")"
# Table IV: means of the departures, the first arrival, the execution (10 - 0.5, 11 - 0.7), the
# total and the distance; the safety ratios are minima over the runs.
expect 0 "| sq | 2 | 1 | 0.600 | 2.400 | 8.500 | 9.900 | 10.500 | 82.000 | 1.500 | 1.100 | 2/2 | 2/2 | 0 |" \
  --paper square --label sq "$d/d" "$d/e"
# Fig. 14/15: stops per agent 0.5 and 0 (two agents): 0.25 ± 0.354; with d twice, 0.5, 0, 0.5:
# 0.333 ± 0.289, completion 10, 11, 10: 10.33 ± 0.58.
expect 0 "| s | 3 | 1 | 0.333 ± 0.289 | 3/3 | 0 | 100.0 | 10.33 ± 0.58 | 1.100 | 0 |" \
  --paper swarm --label s "$d/d" "$d/e" "$d/d"
expect 0 "| s | 2 | 1 | 0.250 ± 0.354 | 2/2 | 0 | 100.0 | 10.50 ± 0.71 | 1.100 | 0 |" \
  --paper swarm --label s "$d/d" "$d/e"
# Agents at goal over all runs: b's one agent and c's none.
expect 0 "| s | 2 | 0.5, 1 | 4.000 ± 1.414 | 1/2 | 2 | 50.0 | 18.00 ± - | 0.800 | 1 |" \
  --paper swarm --label s "$d/b" "$d/c"
expect 0 "| demo | 2 | 1 | 2/2 | 2/2 | 0 | 4/4 | 10.50 | 1.100 | 0 |" --paper seeds --label demo "$d/d" "$d/e"
# --extra appends cells; with --header, names (one "---" per column).
expect 0 "| c | 1 | 1 | 1.00 ± - | 16.00 ± - | 4.00 ± - | 1/1 | 0 | 1/1 | 0 | 1.1 ± 0.74 | 16.62 |" \
  --paper corridor --label c --extra "1.1 ± 0.74 | 16.62" "$d/a"
hdr="$("$bin" --paper corridor --header --extra "paper stops | paper time s")"
want_hdr="| cell | runs | rate | stops | time to goal s | mean vx m/s | collision-free runs | collision events | runs at goal | starved runs | paper stops | paper time s |"
[[ "$(sed -n 1p <<<"$hdr")" == "$want_hdr" ]] || fail "header: $hdr"
[[ "$(sed -n 2p <<<"$hdr")" == "|---|---|---|---|---|---|---|---|---|---|---|---|" ]] || fail "separator: $hdr"
for k in corridor swarm square seeds; do
  h="$("$bin" --paper "$k" --header)"
  n1=$(sed -n 1p <<<"$h" | tr -cd '|' | wc -c)
  n2=$(sed -n 2p <<<"$h" | tr -cd '|' | wc -c)
  row="$("$bin" --paper "$k" --label x "$d/d")"
  n3=$(tr -cd '|' <<<"$row" | wc -c)
  [[ $n1 -eq $n2 && $n1 -eq $n3 ]] || fail "$k: header, separator and row have $n1, $n2, $n3 bars"
done
# Command-line errors.
for bad in "--paper nope $d/a" "--paper corridor --faults $d/a" "--paper swarm --safety $d/a" "--paper seeds"; do
  # shellcheck disable=SC2086
  err="$("$bin" $bad 2>&1 >/dev/null)"
  rc=$?
  [[ $rc -eq 2 && -n "$err" ]] || fail "'$bad' exited $rc: $err"
done
((fails == 0)) && echo "summary_paper.sh: ok"
exit $((fails > 0))
