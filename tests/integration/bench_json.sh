#!/usr/bin/env bash
# mader-bench's --json output (written through nlohmann): the settings, then one object per
# cell, with the keys in the order they have always been written.
#   bench_json.sh BENCH_BIN OUT.json
set -euo pipefail
bin="$1" out="$2"
rm -f "$out"
"$bin" --suites empty --bases minvo --optimizers alt-slsqp --problems 1 --seed 3 --json "$out" >/dev/null
head='{"problems_per_suite":1,"seed":3,"search_budget_ms":30.0,"opt_budget_ms":50.0,"terminal_hold_s":0.0,'
head+='"suites":[{"name":"empty","basis":"minvo","optimizer":"alt-slsqp","problems":1,"success_rate":'
[[ "$(head -c ${#head} "$out")" == "$head" ]] || { echo "bench_json.sh: unexpected start: $(cat "$out")" >&2; exit 1; }
tail_re='"total_ms":\{"median":[-0-9.e+]+,"p95":[-0-9.e+]+,"max":[-0-9.e+]+\},.*'
tail_re+='"failures":\{"search":[0-9]+,"infeasible":[0-9]+,"deadline":[0-9]+,"check":[0-9]+\}\}\]\}$'
grep -qE "$tail_re" "$out" || { echo "bench_json.sh: unexpected cell: $(cat "$out")" >&2; exit 1; }
echo "bench_json.sh: ok"
