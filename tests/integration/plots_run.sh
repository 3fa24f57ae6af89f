#!/usr/bin/env bash
# The figures and run.mcap end to end, on synthetic runs (ctest plots_integration):
#   plots_run.sh PLOTS_FIXTURE MADER_PLOTS WORK_DIR
# 1. a run: plots_fixture writes WORK/run/run.jsonl (2 agents crossing, a trefoil, a static box,
#    window [0, 3] s); `launcher/mader plots` makes series.json, the 4 PNGs and run.mcap; the
#    series is checked (samples, the crossing below the collision line, an event), and run.mcap
#    is read back with @mcap/core (tests/mcap/check_mcap.mjs: 61 /scene frames at 20 Hz from
#    t = 0, 4 /static_obstacles messages, 2 agents);
# 2. a faults sweep's folder of hand-written report.json files: faults_delay.json's counts and its PNG;
# 3. a paper sweep's folder with one corridor run: corridor_speed.json and its PNG;
# 4. bad input: a folder without run.jsonl fails with a message.
set -uo pipefail
fixture="${1:?plots_fixture}" plots="${2:?mader-plots}" work="${3:?work dir}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
py=/usr/bin/python3
mader=("$py" "$root/launcher/mader" plots)
fails=0
fail() { echo "plots_run.sh: FAILED: $*" >&2; fails=$((fails + 1)); }
die() { echo "plots_run.sh: FAILED: $*" >&2; exit 1; }
command -v node >/dev/null || die "node is missing (the MCAP check needs it: apt-get install nodejs npm)"
command -v npm >/dev/null || die "npm is missing (apt-get install npm)"
"$py" -c 'import matplotlib' 2>/dev/null || die "$py has no matplotlib (apt-get install python3-matplotlib)"
export MADER_PLOTS="$plots"
rm -rf "$work"
mkdir -p "$work"

is_png() { [[ -s "$1" && "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" == "89504e470d0a1a0a" ]]; }

# 1. A run.
"$fixture" "$work/run" || die "plots_fixture failed"
"${mader[@]}" "$work/run" > "$work/run.log" 2>&1 || fail "mader plots on the run: $(cat "$work/run.log")"
for f in topview separation speed compute; do
  is_png "$work/run/plots/$f.png" || fail "no PNG $work/run/plots/$f.png"
done
"$py" - "$work/run/plots/series.json" <<'PY' || fail "series.json"
import json, sys
s = json.load(open(sys.argv[1]))
ok = True
def check(c, what):
    global ok
    if not c:
        print("series.json:", what, file=sys.stderr); ok = False
check(len(s["t"]) == 151 and s["t"][0] == 0 and s["t"][-1] == 3, "151 samples over [0, 3]")
aa = s["separation"]["agent_agent"]
# The agents (half 0.2) meet head-on at t = 1.5: box ratio |4 t - 6| / 0.4 there.
check(abs(aa[75]) < 1e-9 and min(aa) < 1, "agent-agent ratio 0 at t = 1.5")
check(abs(aa[0] - 15.0) < 1e-9, "agent-agent ratio 15 at t = 0")
check(s["collision_events"] == 1 and s["events"][0]["b_kind"] == "agent", "one agent-agent event")
e = s["events"][0]
check(abs(e["start"] - 1.4) < 1e-6 and abs(e["end"] - 1.6) < 1e-6, "the event is (1.4, 1.6)")
inside = [t for t, r in zip(s["t"], aa) if r < 1]
check(min(inside) >= e["start"] and max(inside) <= e["end"], "below 1 only inside the event")
check(len(s["agents"]) == 2 and abs(s["agents"][0]["v"][0][10] - 2.0) < 1e-12, "v_x = 2")
check(s["agents"][0]["v_max"] == [2.5, 2.5, 1.0], "v_max")
check(len(s["compute"]) == 2 and len(s["compute"][0]["t"]) == 30, "30 iterations per agent")
check(all(v is not None for v in s["separation"]["agent_static"]), "an agent-static value at every sample")
sys.exit(0 if ok else 1)
PY
[[ -s "$work/run/run.mcap" ]] || fail "no run.mcap"
mkdir -p "$work/mcap-reader"
cp "$root/tests/mcap/package.json" "$root/tests/mcap/package-lock.json" "$root/tests/mcap/check_mcap.mjs" "$work/mcap-reader/"
(cd "$work/mcap-reader" && npm ci --no-audit --no-fund --loglevel=error) > "$work/npm.log" 2>&1 ||
  die "npm ci of @mcap/core failed: $(tail -5 "$work/npm.log")"
node "$work/mcap-reader/check_mcap.mjs" "$work/run/run.mcap" 61 0 20 4 2 || fail "check_mcap.mjs"

# 2. A faults sweep's folder: delay0-mader 2/2 clean, delay100-mader 1/2 (and one broken report, not
# counted), delay0-robust 2/2; loss10-mader is not a delay cell.
report() {  # DIR EVENTS PERCENT
  mkdir -p "$1"
  printf '{"safety": {"collision_events": %s}, "swarm": {"collision_free_percent": %s}}\n' "$2" "$3" > "$1/report.json"
}
f="$work/faults"
report "$f/delay0-mader/run1" 0 100
report "$f/delay0-mader/run2" 0 100
report "$f/delay100-mader/run1" 0 100
report "$f/delay100-mader/run2" 3 80
mkdir -p "$f/delay100-mader/run3" && echo '{"broken' > "$f/delay100-mader/run3/report.json"
report "$f/delay0-robust/run1" 0 100
report "$f/delay0-robust/run2" 0 100
report "$f/loss10-mader/run1" 5 50
"${mader[@]}" --faults "$f" > "$work/faults.log" 2>&1 || fail "mader plots --faults: $(cat "$work/faults.log")"
is_png "$f/plots/faults_delay.png" || fail "no faults_delay.png"
"$py" - "$f/plots/faults_delay.json" <<'PY' || fail "faults_delay.json"
import json, sys
c = json.load(open(sys.argv[1]))["cells"]
got = [(x["mode"], x["delay_ms"], x["runs"], x["collision_free_runs"], x["collision_free_percent"],
        x["runs_without_report"], x["collision_free_agents_percent"]) for x in c]
want = [("mader", 0, 2, 2, 100.0, 0, 100.0), ("mader", 100, 2, 1, 50.0, 1, 90.0),
        ("robust", 0, 2, 2, 100.0, 0, 100.0)]
if got != want:
    print("faults_delay.json:", got, "expected", want, file=sys.stderr); sys.exit(1)
PY

# 3. A paper sweep's folder with one corridor run (the fixture's log).
p="$work/paper"
mkdir -p "$p/corridor100-minvo/run1" "$p/square8/run1"
cp "$work/run/run.jsonl" "$p/corridor100-minvo/run1/"
"${mader[@]}" --corridor "$p" > "$work/corridor.log" 2>&1 || fail "mader plots --corridor: $(cat "$work/corridor.log")"
is_png "$p/plots/corridor_speed_corridor100-minvo.png" || fail "no corridor_speed_corridor100-minvo.png"
"$py" - "$p/plots/corridor_speed.json" <<'PY' || fail "corridor_speed.json"
import json, sys
c = json.load(open(sys.argv[1]))["cells"]
ok = (len(c) == 1 and c[0]["label"] == "corridor100-minvo" and c[0]["obstacles"] == 100
      and c[0]["basis"] == "minvo" and len(c[0]["runs"]) == 1 and c[0]["runs"][0]["x"][0] == -3
      and abs(c[0]["runs"][0]["vx"][10] - 2.0) < 1e-12 and c[0]["v_max"][0] == 2.5)
if not ok:
    print("corridor_speed.json:", json.dumps(c)[:400], file=sys.stderr); sys.exit(1)
PY

# 4. Bad input.
mkdir -p "$work/empty"
err="$("$plots" "$work/empty" 2>&1)" && fail "mader-plots on a folder without run.jsonl exited 0"
[[ "$err" == *"run.jsonl"* ]] || fail "the message does not name run.jsonl: $err"
"${mader[@]}" "$work/empty" >/dev/null 2>&1 && fail "mader plots on a folder without run.jsonl exited 0"
"$plots" --faults-sweep "$work/empty" >/dev/null 2>&1 && fail "--faults-sweep on an empty folder exited 0"
"$plots" "$work/run" --faults-sweep "$work/faults" >/dev/null 2>&1; [[ $? -eq 2 ]] || fail "two modes did not exit 2"
echo '{"type": "header"' > "$work/empty/run.jsonl"
"$plots" "$work/empty" >/dev/null 2>&1 && fail "mader-plots on a broken run.jsonl exited 0"

((fails == 0)) || { echo "plots_run.sh: $fails failures" >&2; exit 1; }
echo "plots_run.sh: ok"
