#!/usr/bin/env bash
# End-to-end runs with DDS Security (mader run --secure, docs/security.md), 3 agents on a circle:
#   secure_runs.sh swap OUT     every goal reached with no collision, every process authenticated
#   secure_runs.sh plain OUT    robust mode, mader-hostile without credentials writing forged,
#                               phantom, past and NaN trajectories and forged acknowledgements:
#                               nothing it writes is taken (no agent and not the monitor rejects
#                               or stores anything of it), every goal reached
#   secure_runs.sh auth OUT     authentication itself, with mader-rtt between two processes: the
#                               same CA's identities match and complete round trips; an identity
#                               of another CA (its own `mader credentials` folder) and a plain participant
#                               are never matched with a secure one
#   secure_runs.sh forged OUT   robust mode, mader-hostile with an identity of its own ("hostile")
#                               writing the same: its samples arrive and every one claiming an
#                               agent's id (trajectories, acknowledgements, the phantom ids) is
#                               refused as forged by every agent and the monitor; every goal reached
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
what="${1:-}" out="${2:-}"
[[ -n "$what" && -n "$out" ]] || { echo "usage: secure_runs.sh swap|plain|auth|forged OUT" >&2; exit 2; }
rm -rf "$out"
mkdir -p "$out"
fail() { echo "secure_runs.sh $what: FAILED: $*" >&2; exit 1; }
# A number from report.json (one key per line): the first value of KEY.
first_of() { grep -o "\"$1\": [-0-9.e+]*" "$out/report.json" | head -1 | awk '{ print $2 + 0 }'; }
# The count of kind KIND that mader-hostile says it sent ({"sent":{"ack":N,...}}).
sent_of() { grep -o "\"$1\":[0-9]*" "$out/hostile.out" | head -1 | cut -d: -f2; }
mader=(/usr/bin/python3 "$root/launcher/mader")
swap=("${mader[@]}" run --agents 3 --formation circle --radius 3 --seed 1 --rate 1
      --timeout 40 --secure --out "$out")
kinds="forged,ack,flood,past,nan"
case "$what" in
  swap)
    # Credentials that are not there: a clear error before DDS starts, from every program.
    bin="$root/build"
    for p in "agent/mader-agent --id 0 --start 0,0,1 --goal 1,0,1" "monitor/mader-monitor --scenario $root/launch-scripts/scenarios/circle4.yaml --out $out/nocreds"; do
      set +e
      err=$(timeout 10 $bin/$p --domain 230 --security "$out/none" 2>&1 >/dev/null); rc=$?
      set -e
      ((rc == 1)) && [[ "$err" == *"cannot read $out/none/ca.pem"* ]] ||
        fail "${p%% *} with no credentials exited $rc: $err"
    done
    for p in obstacles/mader-obstacles broker-free/mader-hostile agent/mader-goal; do
      extra=(); [[ $p == *obstacles ]] && extra=(--scenario "$root/launch-scripts/scenarios/circle4.yaml")
      [[ $p == *goal ]] && extra=(--id 0 --goal 1,0,1)
      set +e
      err=$(timeout 10 "$bin/$p" "${extra[@]}" --domain 230 --security "$out/none" 2>&1 >/dev/null); rc=$?
      set -e
      ((rc == 1)) && [[ "$err" == *"cannot read $out/none/ca.pem"* ]] || fail "$p with no credentials exited $rc: $err"
    done
    "${swap[@]}" || fail "mader run exited $?"
    for i in 0 1 2; do
      grep -q "rejected samples" "$out/agent$i.err" && fail "agent $i rejected samples: $(grep 'rejected samples' "$out/agent$i.err")"
    done
    echo "swap: 3 secure agents reached their goals with no collision"
    ;;
  plain)
    "${swap[@]}" --mode robust --hostile "$kinds" || fail "mader run exited $?"
    for k in forged ack flood; do
      n=$(sent_of "$k")
      ((${n:-0} > 0)) || fail "mader-hostile sent no $k sample: $(cat "$out/hostile.out" "$out/hostile.err")"
    done
    for i in 0 1 2; do
      if grep -q "rejected samples" "$out/agent$i.err"; then
        fail "agent $i received something of the unauthenticated writer: $(grep 'rejected samples' "$out/agent$i.err")"
      fi
      grep -Eq "acknowledgements sent [1-9][0-9]*, peers 2, rejected 0," "$out/agent$i.err" ||
        fail "agent $i: acknowledgements: $(grep acknowledgements "$out/agent$i.err")"
    done
    (( $(first_of rejected_samples) == 0 )) || fail "the monitor rejected $(first_of rejected_samples) samples"
    (( $(first_of unknown_agent_ids) == 0 )) || fail "the monitor saw $(first_of unknown_agent_ids) trajectories of unknown ids"
    echo "plain: mader-hostile sent $(cat "$out/hostile.out"); no agent and not the monitor received any of it"
    ;;
  auth)
    bin="$root/build/broker-free/mader-rtt"
    creds="${MADER_SECURITY_DIR:-$root/build/security}"
    "${mader[@]}" credentials "$creds" --agents 2
    "${mader[@]}" credentials "$out/other-ca" --agents 2
    export CYCLONEDDS_URI="file://$root/broker-free/config/loopback.xml"
    # A domain of this run's own, held by an flock on its lock file as `mader run` holds its own
    # (docs/launcher.md, "The DDS domain").
    locks="${MADER_DOMAIN_LOCKS:-${TMPDIR:-/tmp}/mader-dds-domains}" domain=""
    mkdir -p "$locks"
    for ((k = 0; k < 220; ++k)); do
      d=$(( ($$ + k) % 220 + 10 ))
      exec {domain_fd}>>"$locks/$d.lock"
      if flock -n "$domain_fd"; then domain=$d; break; fi
      exec {domain_fd}>&-
    done
    [[ -n "$domain" ]] || fail "no DDS domain in [10, 229] is free"
    pong=""
    trap '[[ -n "$pong" ]] && kill "$pong" 2>/dev/null; wait 2>/dev/null || true' EXIT
    # rtt NAME PING_CREDS PONG_CREDS: the ping's exit status ("" = plain).
    rtt() {
      local sp=() sq=() rc
      [[ -n "$2" ]] && sp=(--security "$2")
      [[ -n "$3" ]] && sq=(--security "$3")
      "$bin" --role pong --domain "$domain" ${sq[@]+"${sq[@]}"} 2>"$out/$1-pong.err" &
      pong=$!
      set +e
      "$bin" --role ping --domain "$domain" --count 50 --match-timeout 4 ${sp[@]+"${sp[@]}"} \
        >"$out/$1.json" 2>"$out/$1.err"
      rc=$?
      set -e
      kill "$pong" 2>/dev/null || true
      wait "$pong" 2>/dev/null || true
      pong=""
      return $rc
    }
    rtt same "$creds" "$creds" || fail "same CA: $(cat "$out/same.err")"
    grep -q '"lost":0' "$out/same.json" || fail "same CA: round trips lost: $(cat "$out/same.json")"
    rc=0; rtt foreign "$creds" "$out/other-ca" || rc=$?
    ((rc == 3)) || fail "an identity of another CA: the ping exited $rc, expected 3 (no match): $(cat "$out/foreign.err")"
    rc=0; rtt plain-pong "$creds" "" || rc=$?
    ((rc == 3)) || fail "a plain pong: the ping exited $rc, expected 3: $(cat "$out/plain-pong.err")"
    rc=0; rtt plain-ping "" "$creds" || rc=$?
    ((rc == 3)) || fail "a plain ping: exited $rc, expected 3: $(cat "$out/plain-ping.err")"
    echo "auth: the same CA's identities matched ($(cat "$out/same.json")); another CA's and plain participants were never matched"
    ;;
  forged)
    "${swap[@]}" --mode robust --hostile "$kinds" --hostile-auth || fail "mader run exited $?"
    for i in 0 1 2; do
      line=$(grep "rejected samples" "$out/agent$i.err" || true)
      forged=$(grep -o 'forged=[0-9]*' <<<"$line" | cut -d= -f2)
      ((${forged:-0} > 0)) || fail "agent $i refused nothing as forged: '$line'"
      grep -Eq "acknowledgements sent [1-9][0-9]*, peers 2, rejected [1-9]" "$out/agent$i.err" ||
        fail "agent $i refused no forged acknowledgement: $(grep acknowledgements "$out/agent$i.err")"
    done
    grep -q '"rejected_by_reason": ".*forged=[1-9]' "$out/report.json" ||
      fail "the monitor refused nothing as forged: $(grep rejected_by_reason "$out/report.json")"
    # The phantom ids of the flood and the past kind are refused too, not taken as new agents.
    (( $(first_of unknown_agent_ids) == 0 )) || fail "the monitor took $(first_of unknown_agent_ids) trajectories of unknown ids"
    echo "forged: every agent and the monitor refused the authenticated forger's samples ($(grep -h 'rejected samples' "$out/agent0.err"))"
    ;;
  *) echo "secure_runs.sh: unknown run '$what'" >&2; exit 2 ;;
esac
