#!/usr/bin/env bash
# Swap test: starts the obstacle process, the monitor and N agent processes (each its own
# process, talking over Cyclone DDS on loopback), shows progress, prints the report and exits 0
# only if every agent reached its goal with no collision. Leaves no process behind, also when
# interrupted.
#
#   swap.sh --agents N --formation circle|square|sphere --radius R [--obstacles K] [--static K]
#           [--seed S] [--rate r] [--timeout S] [--config agent.yaml] --out DIR
#   swap.sh --scenario FILE [--rate r] [--timeout S] [--config agent.yaml] --out DIR
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$root/build"

agents="" formation="circle" radius="" obstacles=0 static=0 seed=1 rate=1 timeout="" out=""
scenario="" config="" z=1
usage() { sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while (($#)); do
  case "$1" in
    --agents) agents="$2"; shift 2 ;;
    --formation) formation="$2"; shift 2 ;;
    --radius) radius="$2"; shift 2 ;;
    --obstacles) obstacles="$2"; shift 2 ;;
    --static) static="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --rate) rate="$2"; shift 2 ;;
    --timeout) timeout="$2"; shift 2 ;;
    --config) config="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) usage ;;
    *) echo "swap.sh: unknown argument $1" >&2; usage ;;
  esac
done
[[ -n "$out" ]] || { echo "swap.sh: --out DIR is required" >&2; usage; }
num='^[0-9]+([.][0-9]+)?$'
[[ "$rate" =~ $num ]] || { echo "swap.sh: --rate must be a positive number" >&2; exit 2; }

if [[ ! -x "$bin/agent/mader-agent" || ! -x "$bin/monitor/mader-monitor" || ! -x "$bin/obstacles/mader-obstacles" ]]; then
  bash "$root/launch-scripts/build.sh" >/dev/null
fi
mkdir -p "$out"
if [[ -z "$scenario" ]]; then
  [[ "$agents" =~ ^[0-9]+$ && "$radius" =~ $num ]] || { echo "swap.sh: --agents N and --radius R are required without --scenario" >&2; exit 2; }
  [[ "$obstacles" =~ ^[0-9]+$ && "$static" =~ ^[0-9]+$ && "$seed" =~ ^[0-9]+$ ]] || { echo "swap.sh: --obstacles, --static, --seed must be integers" >&2; exit 2; }
  scenario="$out/scenario.yaml"
  {
    echo "name: ${formation}${agents}"
    echo "seed: $seed"
    [[ -n "$timeout" ]] && echo "timeout: $timeout"
    echo "formation: {type: $formation, agents: $agents, radius: $radius, z: $z}"
    if ((obstacles > 0 || static > 0)); then
      echo "obstacles:"
      echo "  random: {dynamic: $obstacles, pillars: $static, radius: $radius}"
    fi
  } > "$scenario"
fi
"$bin/obstacles/mader-scenario" --check "$scenario" >/dev/null

export CYCLONEDDS_URI="file://$root/broker-free/config/loopback.xml"
# A domain of its own per run, so that two runs on one machine never see each other.
domain=$(( ($$ % 200) + 10 ))
mapfile -t agent_lines < <("$bin/obstacles/mader-scenario" --agents "$scenario")
n=${#agent_lines[@]}
# Simulation time 0 once every process is up.
startup=$(awk -v n="$n" 'BEGIN { printf "%.3f", 1.5 + 0.15 * n }')
epoch=$(awk -v s="$startup" -v t="$(date +%s.%N)" 'BEGIN { printf "%.6f", t + s }')

pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for _ in 1 2 3 4 5 6 7 8 9 10; do
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    ((alive)) || break
    sleep 0.2
  done
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; wait "$p" 2>/dev/null || true; done
  pids=()
}
trap 'cleanup' EXIT
trap 'echo "swap.sh: interrupted" >&2; exit 130' INT TERM

common=(--domain "$domain" --epoch "$epoch" --rate "$rate")
"$bin/obstacles/mader-obstacles" --scenario "$scenario" "${common[@]}" 2>"$out/obstacles.err" &
pids+=($!)
mon_args=(--scenario "$scenario" --out "$out" "${common[@]}")
[[ -n "$timeout" ]] && mon_args+=(--timeout "$timeout")
"$bin/monitor/mader-monitor" "${mon_args[@]}" 2>"$out/monitor.err" &
monitor_pid=$!
pids+=($monitor_pid)
for line in "${agent_lines[@]}"; do
  read -r id start goal he vmax amax <<<"$line"
  args=(--id "$id" --start "$start" --goal "$goal" --half-extent "$he" --v-max "$vmax" --a-max "$amax" "${common[@]}")
  [[ -n "$config" ]] && args+=(--config "$config")
  "$bin/agent/mader-agent" "${args[@]}" 2>"$out/agent$id.err" &
  pids+=($!)
done
echo "swap: $n agents, domain $domain, rate $rate, scenario $scenario, out $out"
rc=0
wait "$monitor_pid" || rc=$?
exit "$rc"
