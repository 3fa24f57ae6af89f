#!/usr/bin/env bash
# run_log_integration (ctest): a 3-agent swap through real DDS processes (launch-scripts/swap.sh,
# which stops every process it started, by PID), then run_log_check reads the run's run.jsonl
# with readRunLog and checks it against report.json.
#   run_log_run.sh CHECKER
# The run goes to a temporary folder, removed when the check passes and kept (its path printed)
# when it fails.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
checker="${1:-}"
[[ -x "$checker" ]] || { echo "usage: run_log_run.sh CHECKER (the run_log_check binary)" >&2; exit 2; }
out="$(mktemp -d "${TMPDIR:-/tmp}/run_log_integration.XXXXXX")"
keep=1
trap 'if ((keep)); then echo "run_log_run.sh: the run is in $out" >&2; else rm -rf "$out"; fi' EXIT
rc=0
bash "$root/launch-scripts/swap.sh" --scenario "$root/tests/integration/run_log_swap.yaml" \
  --timeout 40 --rate 1 --out "$out" || rc=$?
((rc == 0)) || echo "run_log_run.sh: swap.sh exited $rc" >&2
# Checked also after a failed run: what the log says is the diagnosis.
"$checker" "$out" --agents 3 || rc=1
((rc == 0)) && keep=0
exit "$rc"
