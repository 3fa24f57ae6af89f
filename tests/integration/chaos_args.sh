#!/usr/bin/env bash
# chaos.sh (ctest) without running a swap: --list is the same for the same seed and differs for
# another; --only picks lines of the full list; 1000 draws stay within the sweep's bounds
# (checked here against the bounds the sweep states, not against chaos.py's table), each kind of
# fault is drawn in some runs and not in others, and delta_DC is the same in every run; bad
# arguments exit 2 with a message before anything starts; and a resumed sweep (every run and
# fault-free world has its result, hand-written) runs nothing and writes the document from the
# reports, with the collisions involving a dead agent in their own column. With the monitor's
# path, also the monitor's refusal of a kill and restart schedule that cannot be (the schedule
# swap.sh hands it, by which it counts those collisions apart).
#   chaos_args.sh SCRATCH_DIR [MADER_MONITOR]
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
chaos="$root/launch-scripts/chaos.sh"
dir="${1:-}" monitor="${2:-}"
[[ -n "$dir" ]] || { echo "usage: chaos_args.sh SCRATCH_DIR [MADER_MONITOR]" >&2; exit 2; }
rm -rf "$dir"
mkdir -p "$dir"
fails=0
fail() { echo "chaos_args.sh: FAILED: $*" >&2; fails=$((fails + 1)); }

# Deterministic for a seed.
a="$(bash "$chaos" --list --runs 20 --seed 7)" || fail "--list exited $?"
b="$(bash "$chaos" --list --runs 20 --seed 7)"
c="$(bash "$chaos" --list --runs 20 --seed 8)"
[[ "$a" == "$b" ]] || fail "--list differs between two calls with seed 7"
[[ "$a" != "$c" ]] || fail "--list is the same for seeds 7 and 8"
[[ "$(wc -l <<<"$a")" == 21 ]] || fail "--list has $(wc -l <<<"$a") lines for 20 runs"
[[ "$(head -1 <<<"$a")" == "delta_DC 575 ms for every run" ]] || fail "first line: $(head -1 <<<"$a")"
# Run k's mix does not depend on how many runs there are, nor on --only.
o="$(bash "$chaos" --list --runs 20 --seed 7 --only 4,2)"
[[ "$(sed -n 2p <<<"$o")" == "$(grep '^run 2|' <<<"$a")" ]] || fail "--only 4,2: run 2 differs"
[[ "$(sed -n 3p <<<"$o")" == "$(grep '^run 4|' <<<"$a")" ]] || fail "--only 4,2: run 4 differs"
[[ "$(grep '^run 5|' <<<"$(bash "$chaos" --list --runs 5 --seed 7)")" == "$(grep '^run 5|' <<<"$a")" ]] ||
  fail "run 5 differs between --runs 5 and --runs 20"

# 1000 draws within the bounds.
bash "$chaos" --list --runs 1000 --seed 11 > "$dir/list1000.txt" || fail "--list 1000 exited $?"
python3 - "$dir/list1000.txt" <<'PY' || fail "draws out of bounds (above)"
import sys
lines = open(sys.argv[1]).read().splitlines()[1:]
assert len(lines) == 1000, len(lines)
bad = []
seen = {k: 0 for k in ["jitter", "dup", "reorder", "partition", "kill", "clock", "hostile", "obstacles"]}
def check(ok, k, what):
    if not ok:
        bad.append(f"run {k}: {what}")
for i, line in enumerate(lines, 1):
    name, world, mix, args = line.split("|")
    check(name == f"run {i}", i, f"name {name}")
    a = args.split()
    def values(flag):
        return [a[j + 1] for j in range(len(a)) if a[j] == flag]
    def one(flag):
        v = values(flag)
        check(len(v) == 1, i, f"{flag} given {len(v)} times")
        return v[0] if v else "nan"
    check(one("--agents") == "10" and one("--radius") == "10" and one("--formation") == "circle", i, "world")
    check(one("--mode") == "robust" and one("--rate") == "1" and one("--timeout") == "90", i, "mode, rate, timeout")
    check(one("--delta-dc-ms") == "575", i, "delta_DC")
    check(1 <= int(one("--seed")) <= 4, i, "world seed")
    k = int(one("--obstacles")); check(0 <= k <= 3, i, f"obstacles {k}")
    seen["obstacles"] += k > 0
    check(world == f"w{one('--seed')}-k{k}", i, f"world key {world}")
    check(0 <= int(one("--delay-ms")) <= 300, i, "delay")
    for flag, lo, hi, key in [("--jitter-ms", 10, 50, "jitter"), ("--dup", 0.05, 0.3, "dup"),
                              ("--reorder", 0.05, 0.3, "reorder")]:
        v = values(flag)
        check(len(v) <= 1 and all(lo <= float(x) <= hi for x in v), i, f"{flag} {v}")
        seen[key] += bool(v)
    loss = values("--loss")
    check(len(loss) <= 1 and all(0 < float(x) <= 0.4 for x in loss), i, f"loss {loss}")
    parts = values("--partition")
    check(len(parts) <= 2, i, f"{len(parts)} partitions")
    seen["partition"] += bool(parts)
    for p in parts:
        ids, span = p.split("@")
        ids = [int(x) for x in ids.split(",")]
        t0, t1 = (float(x) for x in span.split("-"))
        check(1 <= len(ids) <= 5 and len(set(ids)) == len(ids) and all(0 <= x <= 9 for x in ids), i, f"partition ids {ids}")
        check(1.0 <= t0 <= 10.0 and 1.0 - 1e-9 <= t1 - t0 <= 4.0 + 1e-9, i, f"partition span {span}")
    kills, restarts = values("--kill"), values("--restart")
    check(len(kills) == len(restarts) and len(kills) <= 3, i, f"{len(kills)} kills, {len(restarts)} restarts")
    seen["kill"] += bool(kills)
    killed = [int(x.split("@")[0]) for x in kills]
    check(len(set(killed)) == len(killed) and all(0 <= x <= 9 for x in killed), i, f"killed {killed}")
    for kk, rr in zip(kills, restarts):
        ka, kt = kk.split("@"); ra, rt = rr.split("@")
        check(ka == ra and 2.0 <= float(kt) <= 10.0 and 1.0 - 1e-9 <= float(rt) - float(kt) <= 5.0 + 1e-9,
              i, f"kill {kk} restart {rr}")
    offs = values("--clock-offset-ms")
    check(len(offs) <= 4, i, f"{len(offs)} clock offsets")
    seen["clock"] += bool(offs)
    ids = [int(x.split("=")[0]) for x in offs]
    check(len(set(ids)) == len(ids) and all(-50 <= int(x.split("=")[1]) <= 50 for x in offs), i, f"offsets {offs}")
    seen["hostile"] += "--hostile" in a
    # Hostile input runs authenticated, with a forger of its own identity; nothing else does.
    check(("--hostile" in a) == ("--secure" in a) == ("--hostile-auth" in a), i, "hostile without --secure")
    # The mix names what the arguments do.
    check(("hostile" in mix) == ("--hostile" in a) and mix.count("kill ") == len(kills)
          and mix.count("part ") == len(parts), i, f"mix '{mix}'")
for key, n in seen.items():
    if not 100 <= n <= 900:
        bad.append(f"{key} drawn in {n} of 1000 runs")
if bad:
    print("\n".join(bad[:20]), file=sys.stderr)
    sys.exit(1)
PY

# expect NEEDLE ARGS...: chaos.sh ARGS exits 2 and says NEEDLE.
expect() {
  local needle="$1"; shift
  local err rc
  err="$(timeout 20 bash "$chaos" "$@" 2>&1 >/dev/null)"
  rc=$?
  [[ $rc -eq 2 && "$err" == *"$needle"* ]] || fail "'$*' exited $rc (expected 2, '$needle'): $err"
}
expect "--runs K is required" --seed 1 --out "$dir/o"
expect "--runs must be a positive integer" --runs 0 --seed 1 --out "$dir/o"
expect "--runs must be a positive integer" --runs 3x --seed 1 --out "$dir/o"
expect "--seed S is required" --runs 3 --out "$dir/o"
expect "--seed must be a non-negative integer" --runs 3 --seed -1 --out "$dir/o"
expect "--seed must be a non-negative integer" --runs 3 --seed abc --out "$dir/o"
expect "unknown argument --frobnicate" --frobnicate
expect "--only needs a value" --runs 3 --seed 1 --only
expect "--out needs a value" --runs 3 --seed 1 --out --list
expect "'4' is not a run number in 1..3" --runs 3 --seed 1 --only 1,4 --out "$dir/o"
expect "'x' is not a run number in 1..3" --runs 3 --seed 1 --only x --out "$dir/o"
[[ ! -e "$dir/o" ]] || fail "a rejected command made its output folder"

# Resumed: runs 1 and 2 and their worlds have results (hand-written), so nothing runs; the
# document comes from them. Run 1: 1 live collision and 2 with a dead agent, 9 agents at goal
# (its ratio is over those 9, against the same 9 of the fault-free run); run 2: clean.
list="$(bash "$chaos" --list --runs 2 --seed 5)"
out="$dir/out"
report() {  # report FILE EVENTS DEAD REACHED ARRIVAL [STEP]: agent i arrives at ARRIVAL + i STEP
  local agents="" i
  for ((i = 0; i < 10; i++)); do
    local r=false t=null
    ((i < $4)) && r=true t=$(awk -v a="$5" -v s="${6:-0}" -v i="$i" 'BEGIN { print a + s * i }')
    agents+="${agents:+,}{\"id\": $i, \"reached\": $r, \"arrival_time\": $t}"
  done
  cat > "$1" <<JSON
{"safety": {"collision_events": $2, "dead_agent_events": $3}, "agents": [$agents],
 "compute": {"outcomes": {"ack_missing": 7, "emergency_commit": 1}}, "end_reason": "all_at_goal"}
JSON
}
k=0
while IFS="|" read -r name w _ args; do
  [[ "$name" == run* ]] || continue
  k=$((k + 1))
  mkdir -p "$out/run$k" "$out/base/$w"
  echo "$args" > "$out/run$k/args.txt"
  echo "${args%% --fault-seed *}" > "$out/base/$w/args.txt"
  report "$out/base/$w/report.json" 0 0 10 10 0.1  # mean 10.45; 10.4 over agents 0-8
  if ((k == 1)); then report "$out/run1/report.json" 3 2 9 15; else report "$out/run2/report.json" 0 0 10 12; fi
done <<<"$list"
log="$(timeout 60 bash "$chaos" --runs 2 --seed 5 --out "$out" --doc "$dir/chaos.md" 2>&1)" || fail "resumed sweep exited $?: $log"
[[ "$(grep -c 'done before' <<<"$log")" -ge 3 ]] || fail "resumed sweep ran something: $log"
[[ ! -e "$out/run1.log" && ! -e "$out/run2.log" ]] || fail "a resumed run was run again"
docf="$dir/chaos.md"
grep -qF "Made by \`bash launch-scripts/chaos.sh --runs 2 --seed 5\`" "$docf" || fail "doc: command line"
grep -q 'delta_DC = 575 ms for every run' "$docf" || fail "doc: delta_DC"
grep -Eq '^\| 1 \| .* \| 1 \| 2 \| 9 \| 15\.00 \| 10\.45 \| 1\.44 \| 7 \| 1 \| all_at_goal \|$' "$docf" || fail "doc: run 1's row: $(grep '^| 1 |' "$docf")"
grep -Eq '^\| 2 \| .* \| 0 \| 0 \| 10 \| 12\.00 \| 10\.45 \| 1\.15 \| 7 \| 1 \| all_at_goal \|$' "$docf" || fail "doc: run 2's row: $(grep '^| 2 |' "$docf")"
grep -q 'not counting collisions with a dead agent: 1 of 2 (1 events in all); target every run: NOT met' "$docf" || fail "doc: live total"
grep -q 'collision-free, counting them: 1 of 2 (2 events with a dead agent)' "$docf" || fail "doc: total with dead"
grep -q 'agents at goal within the timeout: 19 of 20 (95.0%); target >= 99%: NOT met' "$docf" || fail "doc: at goal"
# A run without its args.txt (interrupted) is not counted as done.
rm "$out/run2/args.txt"
again="$(python3 "$root/launch-scripts/chaos.py" doc 5 2 "$out" cmd)" || fail "chaos.py doc exited $?"
grep -q '^| 2 | .* | not run |' <<<"$again" || fail "an unfinished run counted"
grep -q '^Totals over 1 of 2 runs:' <<<"$again" || fail "the totals count an unfinished run"

# The monitor's schedule: refused with exit 2 and a message, before it writes anything.
if [[ -n "$monitor" ]]; then
  sc="$root/launch-scripts/scenarios/circle4.yaml"
  mon() {  # mon NEEDLE ARGS...
    local needle="$1"; shift
    local err rc
    err="$(timeout 20 "$monitor" --scenario "$sc" --out "$dir/mon" "$@" 2>&1 >/dev/null)"
    rc=$?
    [[ $rc -eq 2 && "$err" == *"$needle"* ]] || fail "mader-monitor $* exited $rc (expected 2, '$needle'): $err"
  }
  mon "expected ID@T" --kill 3@x
  mon "expected ID@T" --restart -1@4
  mon "restarted at 2 while alive" --kill 3@5 --restart 3@2
  mon "killed at 6 while dead" --kill 1@5 --kill 1@6
  mon "no agent 30 in the scenario" --kill 30@5
  [[ ! -e "$dir/mon" ]] || fail "a refused monitor wrote $dir/mon"
fi

if ((fails)); then echo "chaos_args.sh: $fails failed" >&2; exit 1; fi
echo "chaos_args.sh: passed"
