#!/usr/bin/env bash
# rate_rule (ctest): swap.sh's default rate (docs/runtime.md, "The default rate") for a few cores,
# agents and dynamic obstacles, through --print-rate (nothing is started); --rate overrides it;
# bad --cores and --rate values exit 2.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
swap="$root/launch-scripts/swap.sh"
fails=0
fail() { echo "rate_rule.sh: FAILED: $*" >&2; fails=$((fails + 1)); }
# expect RATE ARGS...: swap.sh --print-rate ARGS prints "rate RATE (...)".
expect() {
  local want="$1"; shift
  local got rc
  got="$(bash "$swap" --print-rate "$@" 2>&1)"
  rc=$?
  [[ $rc -eq 0 && "$got" == "rate $want ("* ]] || fail "'$*': expected rate $want, got (exit $rc): $got"
}
# cores agents dynamic -> rate: agents x rate <= 4 per core, 2 per core with dynamic obstacles.
expect 1 --cores 2 --agents 4 --radius 4
expect 1 --cores 2 --agents 8 --radius 4
expect 0.5 --cores 2 --agents 9 --radius 4
expect 0.5 --cores 2 --agents 16 --radius 4
expect 0.25 --cores 2 --agents 17 --radius 4
expect 1 --cores 2 --agents 4 --radius 4 --obstacles 2
expect 0.5 --cores 2 --agents 8 --radius 4 --obstacles 12
expect 0.25 --cores 2 --agents 12 --radius 4 --obstacles 12
expect 1 --cores 16 --agents 16 --radius 4 --obstacles 12
expect 0.25 --cores 1 --agents 16 --radius 4
expect 0.015625 --cores 1 --agents 1000 --radius 4
# Static pillars do not count.
expect 1 --cores 2 --agents 8 --radius 4 --static 20
# --rate overrides the rule.
expect 0.3 --cores 2 --agents 12 --radius 4 --obstacles 12 --rate 0.3
# A scenario file: its counts (demo: 8 agents, 4 dynamic obstacles).
expect 0.5 --cores 2 --scenario "$root/launch-scripts/scenarios/demo.yaml"
expect 1 --cores 8 --scenario "$root/launch-scripts/scenarios/demo.yaml"
# The reason is printed.
out="$(bash "$swap" --print-rate --cores 2 --agents 12 --radius 4 --obstacles 3)"
[[ "$out" == "rate 0.25 (default rule: 12 agents among 3 dynamic obstacles on 2 cores: agents x rate <= 2 per core)" ]] ||
  fail "reason: $out"
# Bad values.
for bad in "--cores 0" "--cores x" "--rate 0" "--rate -1" "--rate abc" "--rate 101"; do
  # shellcheck disable=SC2086
  err="$(bash "$swap" --print-rate --agents 4 --radius 4 $bad 2>&1)"
  rc=$?
  [[ $rc -eq 2 && "$err" == *"${bad%% *}"* ]] || fail "'$bad' exited $rc: $err"
done
((fails == 0)) && echo "rate_rule.sh: ok"
exit $((fails > 0))
