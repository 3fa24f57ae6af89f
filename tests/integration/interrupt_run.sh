#!/usr/bin/env bash
# An interrupted run leaves nothing behind (ctest; docs/launcher.md, "Cleanup"): a 4-agent swap
# (in network namespaces with --netns, as root) is sent SIGINT once every process is up; the
# launcher must exit 130, and none of the processes it started, nor any of its namespaces, may
# be left.   interrupt_run.sh OUT [--netns]
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="${1:?OUT}" extra=("${@:2}")
[[ " ${extra[*]} " != *" --netns "* || $(id -u) -eq 0 ]] || { echo "interrupt_run.sh: --netns needs root" >&2; exit 77; }
rm -rf "$out"
set -m  # the run in a process group of its own, SIGINT not ignored (as in a terminal)
/usr/bin/python3 "$root/launcher/mader" run --scenario "$root/launch-scripts/scenarios/circle4.yaml" \
  --timeout 60 --rate 1 "${extra[@]}" --out "$out" > "$out.log" 2>&1 &
run=$!
descendants() { local p; for p in $(ps -o pid= --ppid "$1"); do echo "$p"; descendants "$p"; done; }
pids=()
for _ in $(seq 300); do  # until the 4 agents run (up to 30 s)
  mapfile -t pids < <(descendants "$run")
  (($(ps -o cmd= -p "$(IFS=,; echo "${pids[*]:-1}")" 2>/dev/null | grep -c mader-agent) == 4)) && break
  sleep 0.1
done
namespaces=$(ip netns list 2>/dev/null | grep -c "^md$run-")
kill -INT "$run"
wait "$run"; rc=$?
fail() { echo "interrupt_run.sh: FAILED: $*" >&2; cat "$out.log" >&2; exit 1; }
((rc == 130)) || fail "exit $rc, expected 130"
left=()
for p in "${pids[@]}"; do [[ -e /proc/$p ]] && left+=("$p"); done
((${#left[@]} == 0)) || fail "processes left: $(ps -o pid=,cmd= -p "$(IFS=,; echo "${left[*]}")")"
[[ -z "$(ip netns list 2>/dev/null | grep "^md$run-")" ]] || fail "namespaces left: $(ip netns list | grep "^md$run-")"
echo "interrupt_run.sh: interrupted with ${#pids[@]} processes and $namespaces namespaces running; exit 130, none left"
