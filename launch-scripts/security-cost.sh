#!/usr/bin/env bash
# What DDS Security costs (docs/security.md, "Cost"), secure against plain, in one run:
#   security-cost.sh OUT [--count N] [--no-swaps]
# 1. mader-rtt: the round trip of a 10-segment trajectory (1 kB) between two processes at
#    200 Hz, N times (default 2000): plain, signed (governance data_protection_kind SIGN) and
#    encrypted (ENCRYPT, what swap.sh --secure uses); median, p95, max and the ping's CPU.
# 2. The 10-agent swap, swap.sh --agents 10 --formation circle --radius 10 --seed 1 --rate 1,
#    plain and with --secure: completion time, the iterations' compute (median, p95) and the CPU
#    of the whole run (every process swap.sh starts, user + system).
# Writes OUT/security-cost.json and prints a table. Takes about 3 minutes.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$root/build"
out="" count=2000 swaps=1
while (($#)); do
  case "$1" in
    --count) [[ $# -ge 2 ]] || { echo "security-cost.sh: --count needs a value" >&2; exit 2; }
             count="$2"; shift 2 ;;
    --no-swaps) swaps=0; shift ;;
    -h|--help) sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
    --*) echo "security-cost.sh: unknown argument $1" >&2; exit 2 ;;
    *) out="$1"; shift ;;
  esac
done
[[ -n "$out" ]] || { echo "security-cost.sh: OUT is required" >&2; exit 2; }
[[ "$count" =~ ^[0-9]+$ ]] || { echo "security-cost.sh: --count must be an integer" >&2; exit 2; }
[[ -x "$bin/broker-free/mader-rtt" ]] || cmake --build "$bin" -j2 --target mader-rtt >/dev/null
mkdir -p "$out"
out="$(cd "$out" && pwd)"
export CYCLONEDDS_URI="file://$root/broker-free/config/loopback.xml"
# Domain 230 (swap.sh's runs take 10..229), held by a lock for as long as this script runs.
lock_dir="${MADER_DOMAIN_LOCKS:-${TMPDIR:-/tmp}/mader-dds-domains}"
mkdir -p "$lock_dir"
exec {lock_fd}>>"$lock_dir/230.lock"
flock -n "$lock_fd" || { echo "security-cost.sh: domain 230 is in use by another run of this script" >&2; exit 2; }

pong_pid=""
cleanup() {
  [[ -z "$pong_pid" ]] && return
  kill -TERM "$pong_pid" 2>/dev/null || true
  wait "$pong_pid" 2>/dev/null || true
  pong_pid=""
}
trap cleanup EXIT
trap 'echo "security-cost.sh: interrupted" >&2; exit 130' INT TERM

enc_dir="${MADER_SECURITY_DIR:-$bin/security}"
sign_dir="$out/credentials-sign"
bash "$root/launch-scripts/security.sh" "$enc_dir" --agents 10
MADER_DATA_PROTECTION=SIGN bash "$root/launch-scripts/security.sh" "$sign_dir" --agents 2
grep -q '<data_protection_kind>SIGN' "$sign_dir/governance.xml" ||
  { echo "security-cost.sh: $sign_dir was made for another protection kind; remove it" >&2; exit 2; }
grep -q '<data_protection_kind>ENCRYPT' "$enc_dir/governance.xml" ||
  { echo "security-cost.sh: $enc_dir does not encrypt; remove it" >&2; exit 2; }

rtt() {  # rtt NAME [--security DIR]
  local name="$1"; shift
  "$bin/broker-free/mader-rtt" --role pong --domain 230 "$@" 2>"$out/rtt-$name-pong.err" &
  pong_pid=$!
  "$bin/broker-free/mader-rtt" --role ping --domain 230 --count "$count" "$@" >"$out/rtt-$name.json" 2>"$out/rtt-$name.err" ||
    { echo "security-cost.sh: mader-rtt $name failed: $(cat "$out/rtt-$name.err")" >&2; exit 1; }
  wait "$pong_pid" || true
  pong_pid=""
  echo "rtt $name: $(cat "$out/rtt-$name.json")"
}
rtt plain
rtt sign --security "$sign_dir"
rtt encrypt --security "$enc_dir"

swap() {  # swap NAME [swap.sh flags]: the run, then its CPU (user + system s of its processes)
  local name="$1"; shift
  local t0 t1
  t0=$(awk '{ print $14 + $15 + $16 + $17 }' /proc/$$/stat)
  bash "$root/launch-scripts/swap.sh" --agents 10 --formation circle --radius 10 --seed 1 --rate 1 \
    --out "$out/swap-$name" "$@" >"$out/swap-$name.log" 2>&1 || echo "security-cost.sh: swap $name exited $? (see $out/swap-$name.log)" >&2
  # This shell's children's CPU, in clock ticks, once swap.sh (which waits for all of its
  # processes) has returned.
  t1=$(awk '{ print $14 + $15 + $16 + $17 }' /proc/$$/stat)
  echo "$(( t1 - t0 ))" > "$out/swap-$name.cpu_ticks"
  echo "swap $name: $(grep -E '^end:' "$out/swap-$name.log" || tail -1 "$out/swap-$name.log")"
}
if ((swaps)); then
  swap plain
  swap secure --secure
fi

python3 - "$out" "$(getconf CLK_TCK)" "$swaps" <<'PY'
import json, os, sys
out, tck, swaps = sys.argv[1], float(sys.argv[2]), sys.argv[3] == "1"
res = {"rtt": {}, "swap": {}}
for name in ("plain", "sign", "encrypt"):
    res["rtt"][name] = json.load(open(f"{out}/rtt-{name}.json"))
print("round trip of a 1 kB trajectory, 200 Hz (us)")
print(f"{'':10}{'median':>10}{'p95':>10}{'max':>10}{'ping CPU/rt':>13}{'lost':>6}")
for name, r in res["rtt"].items():
    print(f"{name:10}{r['rtt_median_us']:10.0f}{r['rtt_p95_us']:10.0f}{r['rtt_max_us']:10.0f}"
          f"{r['ping_cpu_us_per_round_trip']:13.0f}{r['lost']:6d}")
if swaps:
    print("\n10-agent swap (circle, radius 10, seed 1, rate 1)")
    print(f"{'':8}{'reached':>8}{'coll.free%':>11}{'completion s':>13}{'iter ms med':>12}{'p95':>8}"
          f"{'iter CPU ms med':>16}{'run CPU s':>10}")
    for name in ("plain", "secure"):
        r = json.load(open(f"{out}/swap-{name}/report.json"))
        cpu = int(open(f"{out}/swap-{name}.cpu_ticks").read()) / tck
        c = r["compute"]
        s = {"all_reached": r["swarm"]["all_reached"], "collision_free_percent": r["swarm"]["collision_free_percent"],
             "completion_time_s": r["swarm"]["completion_time"], "time_efficiency": r["swarm"]["time_efficiency"],
             "iterations": c["iterations"], "iteration_wall_ms": c["total_ms"], "iteration_cpu_ms": c["share"]["cpu_ms"],
             "starved": r["starved"], "run_cpu_s": cpu}
        res["swap"][name] = s
        print(f"{name:8}{str(s['all_reached']):>8}{s['collision_free_percent']:11.1f}{s['completion_time_s']:13.2f}"
              f"{c['total_ms']['median']:12.2f}{c['total_ms']['p95']:8.2f}{c['share']['cpu_ms']['median']:16.2f}{cpu:10.1f}")
json.dump(res, open(f"{out}/security-cost.json", "w"), indent=2)
print(f"\n{out}/security-cost.json")
PY
