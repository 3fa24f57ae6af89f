#!/usr/bin/env bash
# Swap test: starts the obstacle process, the monitor and N agent processes (each its own
# process, talking over Cyclone DDS on loopback), shows progress, prints the report and exits 0
# only if every agent reached its goal with no collision. Leaves no process behind, also when
# interrupted.
#
#   swap.sh --agents N --formation circle|square|sphere --radius R [--obstacles K] [--static K]
#           [--seed S] [--rate r] [--timeout S] [--config agent.yaml] --out DIR
#   swap.sh --scenario FILE [--seed S] [--rate r] [--timeout S] [--config agent.yaml] --out DIR
#           (--seed: the run's copy of FILE, OUT/scenario.yaml, has seed S: its own random world)
# Deconfliction and faults (docs/faults.md), on the messages between agents:
#   [--mode mader|robust] [--delta-dc-ms D] [--no-ack] [--delay-ms D] [--jitter-ms J] [--loss P]
#   [--dup P] [--reorder P] [--fault SPEC] [--fault-out SPEC] [--fault-obstacles SPEC]
#   [--fault-seed S] [--partition IDS@T0-T1]... [--clock-offset-ms ID=V]... [--republish-ms P]
#   [--kill ID@T]... [--restart ID@T]... [--hostile [KINDS]] [--hostile-auth]
#   [--secure]     DDS Security (docs/security.md): every process authenticates with a certificate
#                  of the project CA (launch-scripts/security.sh makes them, once, into
#                  $MADER_SECURITY_DIR, default build/security), traffic is signed and encrypted,
#                  and agent k's trajectories and acknowledgements are taken only from agent k's
#                  identity. mader-hostile then runs without credentials, or with its own
#                  identity ("hostile") with --hostile-auth
#   [--netns]  every process in a network namespace of its own, joined by a bridge; the delay,
#              jitter, loss and partitions are then applied by the kernel path (iptables NFQUEUE
#              and mader-netq) to the packets between agents instead of the shim (needs root)
#   [--dump-failures DIR [--dump-cap N]]  agents write the requests of iterations that do not
#              commit to DIR (mader-bench --problems-from DIR replays them; docs/planner.md)
# The rate (simulation seconds per wall second): without --rate, the default rule picks it from
# the cores and the agents (docs/runtime.md, "The default rate") and says why:
#   [--cores C]    the cores the rule counts (default: nproc)
#   --print-rate   print the rate the rule picks for this run, and why, and exit (no --out needed)
#   --print-domain print the DDS domain this run would get, and exit (no --out needed)
# Each run takes a DDS domain of its own in [10, 229], held by a lock in $MADER_DOMAIN_LOCKS
# (default ${TMPDIR:-/tmp}/mader-dds-domains) for as long as the run lasts, so that runs started
# side by side on one machine never see each other's messages.
# At the end, a run whose agents were starved of CPU (report.json "starved") is flagged, and
# OUT/replay.html (mader-replay, docs/replay.md) replays the run; a failure to write the page is
# printed but does not change the exit status.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$root/build"

agents="" formation="circle" radius="" obstacles=0 static=0 seed="" rate="" timeout="" out=""
cores="" print_rate=0 print_domain=0
scenario="" config="" z=1
mode="mader" delta_dc_ms="" delay_ms=0 jitter_ms=0 loss=0 dup=0 reorder=0 fault="" fault_out=""
fault_obst="" fault_seed="" hostile="" netns=0 republish_ms=100 no_ack=0 dump_dir="" dump_cap=""
partitions=() offsets=() kills=() restarts=() secure=0 hostile_auth=0
usage() { sed -n '2,31p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2; exit 2; }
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
    --mode) mode="$2"; shift 2 ;;
    --delta-dc-ms) delta_dc_ms="$2"; shift 2 ;;
    --delay-ms) delay_ms="$2"; shift 2 ;;
    --jitter-ms) jitter_ms="$2"; shift 2 ;;
    --loss) loss="$2"; shift 2 ;;
    --dup) dup="$2"; shift 2 ;;
    --reorder) reorder="$2"; shift 2 ;;
    --fault) fault="$2"; shift 2 ;;
    --fault-out) fault_out="$2"; shift 2 ;;
    --fault-obstacles) fault_obst="$2"; shift 2 ;;
    --fault-seed) fault_seed="$2"; shift 2 ;;
    --partition) partitions+=("$2"); shift 2 ;;
    --clock-offset-ms) offsets+=("$2"); shift 2 ;;
    --kill) kills+=("$2"); shift 2 ;;
    --restart) restarts+=("$2"); shift 2 ;;
    --netns) netns=1; shift ;;
    --secure) secure=1; shift ;;
    --hostile-auth) hostile_auth=1; shift ;;
    --cores) cores="$2"; shift 2 ;;
    --print-rate) print_rate=1; shift ;;
    --print-domain) print_domain=1; shift ;;
    --republish-ms) republish_ms="$2"; shift 2 ;;
    --no-ack) no_ack=1; shift ;;
    --dump-failures) dump_dir="$2"; shift 2 ;;
    --dump-cap) dump_cap="$2"; shift 2 ;;
    --hostile)
      if [[ $# -ge 2 && "$2" != --* ]]; then hostile="$2"; shift 2; else hostile="all"; shift; fi ;;
    -h|--help) usage ;;
    *) echo "swap.sh: unknown argument $1" >&2; usage ;;
  esac
done
# A domain of its own per run: the first free one from a start drawn from the PID, held by an
# flock on its lock file (the descriptor stays open until this script and its children end).
. "$root/launch-scripts/domain-lock.sh"
take_domain || { echo "swap.sh: every DDS domain in [10, 229] is taken by another run (or the lock folder cannot be made)" >&2; exit 2; }
if ((print_domain)); then echo "$domain"; exit 0; fi
((print_rate)) || [[ -n "$out" ]] || { echo "swap.sh: --out DIR is required" >&2; usage; }
num='^[0-9]+([.][0-9]+)?$'
[[ -z "$rate" ]] || awk -v r="$rate" -v ok="$([[ "$rate" =~ $num ]] && echo 1)" 'BEGIN { exit !(ok && r > 0 && r <= 100) }' ||
  { echo "swap.sh: --rate must be a number in (0, 100]" >&2; exit 2; }
[[ -n "$cores" ]] || cores=$(nproc)
[[ "$cores" =~ ^[1-9][0-9]*$ ]] || { echo "swap.sh: --cores must be a positive integer" >&2; exit 2; }
[[ "$mode" == mader || "$mode" == robust ]] || { echo "swap.sh: --mode must be mader or robust" >&2; exit 2; }
for v in "$delay_ms" "$jitter_ms" "$loss" "$dup" "$reorder" "$republish_ms" ${delta_dc_ms:+"$delta_dc_ms"}; do
  [[ "$v" =~ $num ]] || { echo "swap.sh: '$v' is not a non-negative number" >&2; exit 2; }
done
[[ -z "$fault_seed" || "$fault_seed" =~ ^[0-9]+$ ]] || { echo "swap.sh: --fault-seed must be an integer" >&2; exit 2; }
ev='^[0-9]+@[0-9]+([.][0-9]+)?$'
for e in ${kills[@]+"${kills[@]}"} ${restarts[@]+"${restarts[@]}"}; do
  [[ "$e" =~ $ev ]] || { echo "swap.sh: '$e': expected ID@T (T in simulation seconds)" >&2; exit 2; }
done
for e in ${offsets[@]+"${offsets[@]}"}; do
  [[ "$e" =~ ^[0-9]+=-?[0-9]+([.][0-9]+)?$ ]] || { echo "swap.sh: '$e': expected ID=MS for --clock-offset-ms" >&2; exit 2; }
done
# The inter-agent fault: the simple options first, then --fault's items (which may not repeat them).
spec=""
add_item() { spec="${spec:+$spec,}$1"; }
awk -v d="$delay_ms" 'BEGIN { exit !(d > 0) }' && add_item "delay=${delay_ms}ms"
awk -v d="$jitter_ms" 'BEGIN { exit !(d > 0) }' && add_item "jitter=uniform:${jitter_ms}ms"
awk -v d="$loss" 'BEGIN { exit !(d > 0) }' && add_item "loss=$loss"
awk -v d="$dup" 'BEGIN { exit !(d > 0) }' && add_item "dup=$dup"
awk -v d="$reorder" 'BEGIN { exit !(d > 0) }' && add_item "reorder=$reorder"
[[ -n "$fault" ]] && add_item "$fault"
# RMADER's choice: delta_DC = delay + 75 ms unless given.
[[ -n "$delta_dc_ms" ]] || delta_dc_ms=$(awk -v d="$delay_ms" 'BEGIN { printf "%g", d + 75 }')

# The default rate (docs/runtime.md, "The default rate"): at rate r an agent asks for about
# r / 0.08 iterations per wall second, so the CPU the swarm wants grows as agents x rate. The
# rule halves the rate from 1 until agents x rate <= 4 per core (2 per core with dynamic
# obstacles, whose iterations cost several times more), and stops at 1/64.
#   rate_rule CORES AGENTS DYNAMIC_OBSTACLES -> "RATE|WHY"
rate_rule() {
  awk -v c="$1" -v n="$2" -v d="$3" 'BEGIN {
    per = (d > 0) ? 2 : 4; r = 1
    while (n * r > per * c && r > 1 / 64) r /= 2
    among = (d > 0) ? (" among " d " dynamic obstacles") : ""
    printf "%g|%d agents%s on %d cores: agents x rate <= %d per core", r, n, among, c, per
    if (n * r > per * c) printf " not reached at the lowest rate, 1/64"
    printf "\n"
  }'
}
if ((print_rate)) && [[ -z "$scenario" ]]; then
  # No scenario to read: the counts from the flags (no build needed).
  [[ "$agents" =~ ^[0-9]+$ && "$obstacles" =~ ^[0-9]+$ ]] || { echo "swap.sh: --print-rate needs --agents N (and --obstacles K) or --scenario" >&2; exit 2; }
  if [[ -n "$rate" ]]; then echo "rate $rate (given by --rate)"; exit 0; fi
  r="$(rate_rule "$cores" "$agents" "$obstacles")"
  echo "rate ${r%%|*} (default rule: ${r#*|})"
  exit 0
fi

if ((print_rate)) && [[ -x "$bin/scenario/mader-scenario" ]]; then
  :  # only the scenario is read
elif [[ ! -x "$bin/agent/mader-agent" || ! -x "$bin/monitor/mader-monitor" || ! -x "$bin/obstacles/mader-obstacles" || ! -x "$bin/scenario/mader-scenario" ]]; then
  bash "$root/launch-scripts/build.sh" >/dev/null
fi
((print_rate)) || mkdir -p "$out"
if [[ -z "$scenario" ]]; then
  [[ "$agents" =~ ^[0-9]+$ && "$radius" =~ $num ]] || { echo "swap.sh: --agents N and --radius R are required without --scenario" >&2; exit 2; }
  seed="${seed:-1}"
  [[ "$obstacles" =~ ^[0-9]+$ && "$static" =~ ^[0-9]+$ && "$seed" =~ ^[0-9]+$ ]] || { echo "swap.sh: --obstacles, --static, --seed must be integers" >&2; exit 2; }
  scenario="$out/scenario.yaml"
  ((print_rate)) && scenario="$(mktemp "${TMPDIR:-/tmp}/swap-rate.XXXXXX.yaml")"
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
elif [[ -n "$seed" ]] && ((!print_rate)); then
  # The scenario with the run's seed (the counts, and so the rate, do not depend on it).
  bash "$root/launch-scripts/seed-scenario.sh" "$scenario" "$seed" "$out/scenario.yaml"
  scenario="$out/scenario.yaml"
fi
summary="$("$bin/scenario/mader-scenario" --check "$scenario")"
# "NAME: N agents, K dynamic obstacles, ..."
n_agents=$(sed -n 's/.*: \([0-9]*\) agents, .*/\1/p' <<<"$summary")
n_dynamic=$(sed -n 's/.* \([0-9]*\) dynamic obstacles.*/\1/p' <<<"$summary")
[[ "$n_agents" =~ ^[0-9]+$ && "$n_dynamic" =~ ^[0-9]+$ ]] || { echo "swap.sh: cannot read the counts from '$summary'" >&2; exit 2; }
if [[ -n "$rate" ]]; then
  rate_why="given by --rate"
else
  r="$(rate_rule "$cores" "$n_agents" "$n_dynamic")"
  rate="${r%%|*}" rate_why="default rule: ${r#*|}"
fi
if ((print_rate)); then
  echo "rate $rate ($rate_why)"
  exit 0
fi
[[ -n "$fault_seed" ]] || fault_seed=$(awk '/^seed:/ { print $2; exit }' "$scenario")
[[ "$fault_seed" =~ ^[0-9]+$ ]] || fault_seed=1

export CYCLONEDDS_URI="file://$root/broker-free/config/loopback.xml"
if ((netns)); then
  [[ $(id -u) -eq 0 ]] || { echo "swap.sh: --netns needs root (network namespaces, iptables NFQUEUE)" >&2; exit 77; }
  for t in ip iptables-legacy; do
    command -v "$t" >/dev/null || { echo "swap.sh: --netns needs $t (launch-scripts/deps.sh installs it)" >&2; exit 2; }
  done
  [[ -x "$bin/broker-free/mader-netq" ]] || { echo "swap.sh: --netns needs build/broker-free/mader-netq" >&2; exit 2; }
  export CYCLONEDDS_URI="file://$root/broker-free/config/netns.xml"
fi
mapfile -t agent_lines < <("$bin/scenario/mader-scenario" --agents "$scenario")
n=${#agent_lines[@]}
# Every kill and restart names an agent of the scenario (checked before anything starts).
for e in ${kills[@]+"${kills[@]}"} ${restarts[@]+"${restarts[@]}"}; do
  found=0
  for line in "${agent_lines[@]}"; do read -r id _ <<<"$line"; [[ "$id" == "${e%@*}" ]] && found=1; done
  ((found)) || { echo "swap.sh: '$e': no agent ${e%@*} in the scenario" >&2; exit 2; }
done
sec=()
if ((secure)); then
  ((!netns)) || { echo "swap.sh: --secure and --netns together are not supported" >&2; exit 2; }
  sec_dir="${MADER_SECURITY_DIR:-$bin/security}"
  max_id=-1
  for line in "${agent_lines[@]}"; do read -r id _ <<<"$line"; ((id > max_id)) && max_id=$id; done
  bash "$root/launch-scripts/security.sh" "$sec_dir" --agents $((max_id + 1)) ||
    { echo "swap.sh: --secure: cannot make the credentials in $sec_dir" >&2; exit 2; }
  sec=(--security "$sec_dir")
elif ((hostile_auth)); then
  echo "swap.sh: --hostile-auth needs --secure" >&2; exit 2
fi
# Simulation time 0 once every process is up (namespaces take a moment more to set up).
startup=$(awk -v n="$n" -v ns="$netns" 'BEGIN { printf "%.3f", 1.5 + 0.15 * n + (ns ? 1.0 + 0.1 * n : 0) }')
epoch=$(awk -v s="$startup" -v t="$(date +%s.%N)" 'BEGIN { printf "%.6f", t + s }')

pids=()
declare -A agent_pid agent_line
nslist=()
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
  local ns
  for ns in ${nslist[@]+"${nslist[@]}"}; do ip netns del "$ns" 2>/dev/null || true; done
  nslist=()
}
trap 'cleanup' EXIT
trap 'echo "swap.sh: interrupted" >&2; exit 130' INT TERM

common=(--domain "$domain" --epoch "$epoch" --rate "$rate")
hub=()
declare -A in_ns=()
if ((netns)); then
  # Names unique to this run (PID), so that two runs never clash: a switch namespace with the
  # bridge, a hub namespace for the obstacle process and the monitor, one per agent.
  tag="md$$"
  if ! ip netns add "$tag-sw" 2>"$out/netns.err"; then
    echo "swap.sh: --netns: cannot create a network namespace here ($(cat "$out/netns.err")); needs root with CAP_SYS_ADMIN and CAP_NET_ADMIN" >&2
    exit 77
  fi
  nslist+=("$tag-sw")
  ip -n "$tag-sw" link set lo up
  ip -n "$tag-sw" link add br0 type bridge
  ip -n "$tag-sw" link set br0 up
  # mkns NAME PORT ADDRESS: a namespace joined to the bridge by a veth pair.
  mkns() {
    ip netns add "$1" && nslist+=("$1")
    ip -n "$tag-sw" link add "$2" type veth peer name eth0 netns "$1"
    ip -n "$tag-sw" link set "$2" master br0 up
    ip -n "$1" link set lo up
    ip -n "$1" addr add "$3/16" dev eth0
    ip -n "$1" link set eth0 up
    ip -n "$1" route add 224.0.0.0/4 dev eth0
  }
  mkns "$tag-hub" hub 10.201.2.1
  hub=(ip netns exec "$tag-hub")
  for line in "${agent_lines[@]}"; do
    read -r id _ <<<"$line"
    ((id <= 250)) || { echo "swap.sh: --netns addresses agents 0..250 only" >&2; exit 2; }
    mkns "$tag-a$id" "a$id" "10.201.1.$((id + 1))"
    in_ns[$id]="$tag-a$id"
    # Packets from the other agents go through mader-netq (delay, loss, partition).
    ip netns exec "$tag-a$id" iptables-legacy -A INPUT -p udp -s 10.201.1.0/24 -j NFQUEUE \
      --queue-num 0 --queue-bypass
    nq=(--queue 0 --id "$id" --seed "$fault_seed" --epoch "$epoch" --rate "$rate")
    [[ -n "$spec" ]] && nq+=(--fault "$spec")
    for p in ${partitions[@]+"${partitions[@]}"}; do nq+=(--partition "$p"); done
    ip netns exec "$tag-a$id" "$bin/broker-free/mader-netq" "${nq[@]}" \
      >"$out/netq$id.out" 2>"$out/netq$id.err" &
    pids+=($!)
  done
  for line in "${agent_lines[@]}"; do
    read -r id _ <<<"$line"
    for _ in $(seq 100); do grep -q ready "$out/netq$id.out" 2>/dev/null && break; sleep 0.05; done
    grep -q ready "$out/netq$id.out" || { echo "swap.sh: mader-netq $id did not start: $(cat "$out/netq$id.err")" >&2; exit 1; }
  done
fi
${hub[@]+"${hub[@]}"} "$bin/obstacles/mader-obstacles" --scenario "$scenario" "${common[@]}" ${sec[@]+"${sec[@]}"} 2>"$out/obstacles.err" &
pids+=($!)
mon_args=(--scenario "$scenario" --out "$out" "${common[@]}" ${sec[@]+"${sec[@]}"})
[[ -n "$timeout" ]] && mon_args+=(--timeout "$timeout")
# The monitor knows when agents are dead (kill to restart): collisions involving a dead agent
# are counted apart in report.json (safety.dead_agent_events).
for e in ${kills[@]+"${kills[@]}"}; do mon_args+=(--kill "$e"); done
for e in ${restarts[@]+"${restarts[@]}"}; do mon_args+=(--restart "$e"); done
${hub[@]+"${hub[@]}"} "$bin/monitor/mader-monitor" "${mon_args[@]}" 2>"$out/monitor.err" &
monitor_pid=$!
pids+=($monitor_pid)
# Starts agent ID (again, with --recover, when $2 is set).
start_agent() {
  local id="$1" recover="${2:-}" start goal he vmax amax ws
  read -r _ start goal he vmax amax ws <<<"${agent_line[$id]}"
  local args=(--id "$id" --start "$start" --goal "$goal" --half-extent "$he" --v-max "$vmax"
              --a-max "$amax" --workspace "$ws" "${common[@]}" --mode "$mode" --delta-dc-ms "$delta_dc_ms"
              --fault-seed "$fault_seed" --republish-ms "$republish_ms" --peers "$peer_ids"
              ${sec[@]+"${sec[@]}"} --vehicle-file "$out/vehicle$id.json")
  [[ -n "$config" ]] && args+=(--config "$config")
  ((no_ack)) && args+=(--no-ack)
  [[ -n "$dump_dir" ]] && args+=(--dump-failures "$dump_dir")
  [[ -n "$dump_cap" ]] && args+=(--dump-cap "$dump_cap")
  # In namespaces the kernel path applies the inter-agent faults; otherwise the shim does.
  ((netns)) || [[ -z "$spec" ]] || args+=(--fault "$spec")
  [[ -n "$fault_out" ]] && args+=(--fault-out "$fault_out")
  [[ -n "$fault_obst" ]] && args+=(--fault-obstacles "$fault_obst")
  local p o
  ((netns)) || for p in ${partitions[@]+"${partitions[@]}"}; do args+=(--partition "$p"); done
  for o in ${offsets[@]+"${offsets[@]}"}; do
    [[ "${o%%=*}" == "$id" ]] && args+=(--clock-offset "$(awk -v v="${o#*=}" 'BEGIN { printf "%.6f", v / 1000 }')")
  done
  if [[ -n "$recover" ]]; then
    args+=(--recover)
    ${in_ns[$id]:+ip netns exec "${in_ns[$id]}"} "$bin/agent/mader-agent" "${args[@]}" 2>>"$out/agent$id.err" &
  else
    ${in_ns[$id]:+ip netns exec "${in_ns[$id]}"} "$bin/agent/mader-agent" "${args[@]}" 2>"$out/agent$id.err" &
  fi
  agent_pid[$id]=$!
  pids+=($!)
}
# Every agent knows the swarm (robust mode's acknowledged commit waits for each live one).
peer_ids=""
for line in "${agent_lines[@]}"; do
  read -r id _ <<<"$line"
  peer_ids+="${peer_ids:+,}$id"
done
for line in "${agent_lines[@]}"; do
  read -r id _ <<<"$line"
  agent_line[$id]="$line"
  start_agent "$id"
done
if [[ -n "$hostile" ]]; then
  hostile_sec=()
  ((hostile_auth)) && hostile_sec=("${sec[@]}")
  ${hub[@]+"${hub[@]}"} "$bin/broker-free/mader-hostile" --domain "$domain" --epoch "$epoch" --rate "$rate" --kinds "$hostile" \
    --seed "$fault_seed" ${hostile_sec[@]+"${hostile_sec[@]}"} 2>"$out/hostile.err" >"$out/hostile.out" &
  pids+=($!)
fi
echo "swap: $n agents, domain $domain, rate $rate ($rate_why), mode $mode${spec:+, fault $spec}$( ((secure)) && echo ", secure"), scenario $scenario, out $out"
# Crash and restart events, in time order: "T kill|restart ID".
events=()
for e in ${kills[@]+"${kills[@]}"}; do events+=("${e#*@} kill ${e%@*}"); done
for e in ${restarts[@]+"${restarts[@]}"}; do events+=("${e#*@} restart ${e%@*}"); done
if ((${#events[@]})); then
  mapfile -t events < <(printf '%s\n' "${events[@]}" | sort -g)
  for e in "${events[@]}"; do
    read -r t what id <<<"$e"
    [[ -n "${agent_line[$id]:-}" ]] || { echo "swap.sh: --$what $id@$t: no agent $id" >&2; exit 2; }
    due=$(awk -v t="$t" -v r="$rate" -v ep="$epoch" 'BEGIN { printf "%.6f", ep + t / r }')
    while kill -0 "$monitor_pid" 2>/dev/null &&
          awk -v d="$due" -v n="$(date +%s.%N)" 'BEGIN { exit !(n < d) }'; do
      sleep 0.02
    done
    kill -0 "$monitor_pid" 2>/dev/null || break
    if [[ "$what" == kill ]]; then
      echo "swap: t=$t kill -9 agent $id (pid ${agent_pid[$id]})"
      kill -KILL "${agent_pid[$id]}" 2>/dev/null || true
      wait "${agent_pid[$id]}" 2>/dev/null || true
    else
      echo "swap: t=$t restart agent $id"
      start_agent "$id" recover
    fi
  done
fi
rc=0
wait "$monitor_pid" || rc=$?
# A command line the monitor refused (a kill and restart schedule out of order, for example).
((rc == 2)) && echo "swap.sh: the monitor refused its arguments: $(tail -n 2 "$out/monitor.err")" >&2
# The replay page (docs/replay.md), once every process of the run has stopped: OUT/replay.html
# from OUT/run.jsonl. A failure to write it is printed and does not change the exit status, which
# stays the run's (the monitor's verdict).
cleanup
if [[ ! -s "$out/run.jsonl" ]]; then
  echo "swap: no replay page: the monitor wrote no $out/run.jsonl" >&2
elif [[ ! -x "$bin/monitor/mader-replay" ]]; then
  echo "swap: no replay page: $bin/monitor/mader-replay is not built (cmake --build build --target mader-replay)" >&2
elif "$bin/monitor/mader-replay" "$out" >"$out/replay.out" 2>"$out/replay.err"; then
  echo "swap: replay $out/replay.html"
else
  echo "swap: the replay page was not written: $(tail -n 3 "$out/replay.err")" >&2
fi
# Starved agents (the monitor's rule, docs/runtime.md, "Compute share"): their figures are those of
# a machine that could not keep up, whatever the outcome.
if grep -q '"starved": true' "$out/report.json" 2>/dev/null; then
  why=$(sed -n 's/^ *"starved_reason": "\(.*\)",\{0,1\}$/\1/p' "$out/report.json")
  echo "swap: WARNING: the agents were starved of CPU at rate $rate on $(nproc) cores ($why)."
  echo "swap: WARNING: their compute figures, over-budget plans and deadlines are the machine's, not the planner's; a lower --rate gives each agent more CPU per simulated second."
fi
# The figures and the Foxglove scene (docs/plots.md): OUT/plots/*.png, OUT/run.mcap, once every
# process has stopped. A failure is printed; the exit status stays the run's.
cleanup
bash "$root/launch-scripts/plots.sh" "$out" > "$out/plots.log" 2>&1 ||
  echo "swap: plots failed, the run's status is unchanged ($out/plots.log: $(tail -1 "$out/plots.log"))" >&2
exit "$rc"
