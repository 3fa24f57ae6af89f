#!/usr/bin/env bash
# End-to-end fault runs through real DDS processes (ctest; docs/faults-design.md):
#   fault_runs.sh crash OUT     a 4-agent swap, agent 1 killed with -9 at t = 2 s and restarted
#                               at t = 4 s: every goal reached, no collision, and the restarted
#                               agent's flown path has no jump (it resumed from its vehicle)
#   fault_runs.sh hostile OUT   a 4-agent swap in robust mode with dynamic obstacles while
#                               mader-hostile publishes malformed and forged trajectories and
#                               acknowledgements: every goal reached, no collision, and bad
#                               samples rejected and counted (forged ones too)
#   fault_runs.sh partition OUT a 4-agent swap through two trefoils in robust mode with agents 0
#                               and 1 cut off from 2 and 3 for 4 s while they cross: every goal
#                               reached, no collision, messages cut, and commits held back for
#                               missing acknowledgements (emergency commits are counted)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
what="${1:-}" out="${2:-}"
[[ -n "$what" && -n "$out" ]] || { echo "usage: fault_runs.sh crash|hostile|partition OUT" >&2; exit 2; }
rm -rf "$out"
# A number from report.json (indented, one key per line): the largest value of KEY.
max_of() { grep -o "\"$1\": [-0-9.e+]*" "$out/report.json" | awk '{ if ($2 > m || NR == 1) m = $2 } END { print m + 0 }'; }
fail() { echo "fault_runs.sh $what: FAILED: $*" >&2; exit 1; }
case "$what" in
  crash)
    bash "$root/launch-scripts/swap.sh" --agents 4 --formation circle --radius 4 --seed 3 --timeout 60 --rate 1 \
      --mode robust --kill 1@2 --restart 1@4 --out "$out"
    grep -q "recovered committed trajectory" "$out/agent1.err" || fail "agent 1 did not recover: $(cat "$out/agent1.err")"
    jump=$(max_of max_position_jump)
    awk -v j="$jump" 'BEGIN { exit !(j <= 1e-6) }' || fail "a flown path jumps by $jump m"
    echo "crash: recovered, largest jump of a flown path $jump m"
    ;;
  hostile)
    bash "$root/launch-scripts/swap.sh" --scenario "$root/launch-scripts/scenarios/circle4.yaml" --timeout 60 --rate 1 \
      --mode robust --hostile --out "$out"
    rejected=$(max_of rejected_samples)
    ((rejected > 0)) || fail "the monitor rejected nothing"
    for i in 0 1 2 3; do
      grep -q "rejected samples: .*non_finite=" "$out/agent$i.err" || fail "agent $i rejected no NaN sample"
      grep -q "forged=" "$out/agent$i.err" || fail "agent $i rejected no forged sample"
      # Every other agent took part in the acknowledged commit; the hostile ones were refused.
      grep -Eq "acknowledgements sent [1-9][0-9]*, peers 3, rejected [1-9]" "$out/agent$i.err" ||
        fail "agent $i: acknowledgements: $(grep acknowledgements "$out/agent$i.err")"
    done
    echo "hostile: monitor rejected $rejected samples; every agent rejected NaN and forged samples and acknowledgements"
    ;;
  partition)
    # While commits wait, agents rest at the ends of their plans, next to the trefoils' paths
    # (docs/faults-design.md, "Emergency commits"). Before the emergency commits and the 3 s
    # hold of robust mode, an agent was hit by an obstacle in every run of this case.
    bash "$root/launch-scripts/swap.sh" --scenario "$root/launch-scripts/scenarios/circle4.yaml" --timeout 60 --rate 1 \
      --mode robust --partition 0,1@0.5-4.5 --out "$out"
    dropped=$(max_of dropped)
    ((dropped > 0)) || fail "the partition cut no message"
    missing=$(max_of ack_missing)
    ((missing > 0)) || fail "no commit waited for a missing acknowledgement"
    # A run may have no emergency commit (then no agent prints the line): count, do not require.
    emergency=$(cat "$out"/agent*.err | { grep -o 'emergency commits [0-9]*' || true; } | awk '{ s += $3 } END { print s + 0 }')
    echo "partition: $dropped messages cut, $missing commits held back for acknowledgements, $emergency emergency commits, no collision"
    ;;
  *) echo "fault_runs.sh: unknown run '$what'" >&2; exit 2 ;;
esac
