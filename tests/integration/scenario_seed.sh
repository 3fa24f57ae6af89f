#!/usr/bin/env bash
# seed-scenario.sh (ctest), what swap.sh --scenario FILE --seed S runs: the copy has the seed,
# the original's agents and name, and its own random obstacles (those of the seed: the copy with
# the original's seed has the original's); a relative octomap path is made absolute; bad
# arguments exit 2 and an invalid scenario 1.
#   scenario_seed.sh SCENARIO_BIN SCRATCH_DIR
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="${1:-}" dir="${2:-}"
[[ -x "$bin" && -n "$dir" ]] || { echo "usage: scenario_seed.sh SCENARIO_BIN SCRATCH_DIR" >&2; exit 2; }
seeder="$root/launch-scripts/seed-scenario.sh"
demo="$root/launch-scripts/scenarios/demo.yaml"
rm -rf "$dir"
mkdir -p "$dir"
fails=0
fail() { echo "scenario_seed.sh: FAILED: $*" >&2; fails=$((fails + 1)); }

for s in 4 7 8; do
  bash "$seeder" "$demo" "$s" "$dir/demo$s.yaml" || fail "seed $s: exit $?"
done
[[ "$(grep -c '^seed:' "$dir/demo7.yaml")" == 1 && "$(grep '^seed:' "$dir/demo7.yaml")" == "seed: 7" ]] ||
  fail "the copy's seed: $(grep '^seed' "$dir/demo7.yaml")"
[[ "$("$bin" --check "$dir/demo7.yaml")" == "demo: 8 agents, 4 dynamic obstacles, 4 static, timeout 90 s" ]] ||
  fail "check: $("$bin" --check "$dir/demo7.yaml")"
[[ "$("$bin" --agents "$dir/demo7.yaml")" == "$("$bin" --agents "$demo")" ]] || fail "the agents differ"
[[ "$("$bin" --obstacles "$dir/demo4.yaml")" == "$("$bin" --obstacles "$demo")" ]] ||
  fail "the copy with the original's seed has other obstacles"
o7="$("$bin" --obstacles "$dir/demo7.yaml")" o8="$("$bin" --obstacles "$dir/demo8.yaml")"
[[ "$(wc -l <<<"$o7")" == 8 ]] || fail "seed 7: $(wc -l <<<"$o7") obstacles"
[[ "$o7" != "$("$bin" --obstacles "$demo")" && "$o7" != "$o8" ]] || fail "seeds 4, 7 and 8 give the same obstacles"
# The same seed twice: the same world.
bash "$seeder" "$demo" 7 "$dir/again.yaml"
[[ "$("$bin" --obstacles "$dir/again.yaml")" == "$o7" ]] || fail "seed 7 twice: two worlds"

# No seed and no name in the original, a relative octomap: all three fixed in the copy.
mkdir -p "$dir/src"
: > "$dir/src/map.bt"
cat > "$dir/src/w.yaml" <<'YAML'
formation: {type: circle, agents: 2, radius: 3, z: 1}
obstacles:
  random: {dynamic: 2, pillars: 1, radius: 3}
  octomap: map.bt
YAML
bash "$seeder" "$dir/src/w.yaml" 3 "$dir/w3.yaml" || fail "w.yaml: exit $?"
grep -qx "seed: 3" "$dir/w3.yaml" || fail "no seed line: $(cat "$dir/w3.yaml")"
grep -qx "  octomap: $dir/src/map.bt" "$dir/w3.yaml" || fail "octomap not absolute: $(cat "$dir/w3.yaml")"
[[ "$("$bin" --check "$dir/w3.yaml")" == "w: 2 agents, 2 dynamic obstacles, 1 static, timeout 60 s" ]] ||
  fail "w3 check: $("$bin" --check "$dir/w3.yaml" 2>&1)"

# Errors.
expect() {
  local code="$1" needle="$2"; shift 2
  local err rc
  err="$(bash "$seeder" "$@" 2>&1)"
  rc=$?
  [[ $rc -eq $code && "$err" == *"$needle"* ]] || fail "'$*' exited $rc (expected $code): $err"
}
expect 2 "seed must be" "$demo" x "$dir/x.yaml"
expect 2 "seed must be" "$demo" -1 "$dir/x.yaml"
expect 2 "seed must be" "$demo" 4294967296 "$dir/x.yaml"
expect 2 "no scenario file" "$dir/none.yaml" 1 "$dir/x.yaml"
expect 2 "usage" "$demo" 1
expect 2 "overwrite" "$dir/w3.yaml" 1 "$dir/w3.yaml"
echo "formation: {type: circle, agents: 0, radius: 3}" > "$dir/bad.yaml"
expect 1 "not a valid scenario" "$dir/bad.yaml" 1 "$dir/bad1.yaml"
[[ ! -e "$dir/bad1.yaml" && -z "$(ls "$dir" | grep tmp)" ]] || fail "an invalid copy was left behind"
((fails == 0)) && echo "scenario_seed.sh: ok"
exit $((fails > 0))
