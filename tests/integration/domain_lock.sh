#!/usr/bin/env bash
# The DDS domains of swap.sh (mader run): with every domain but one held by another process, a
# run gets that one; with all of them held, it stops with an error instead of sharing one.
#   domain_lock.sh SWAP_SH WORK_DIR
set -euo pipefail
swap="$1" work="$2"
rm -rf "$work"
mkdir -p "$work/locks"
export MADER_DOMAIN_LOCKS="$work/locks"
holder=""
cleanup() { [[ -z "$holder" ]] || kill "$holder" 2>/dev/null || true; }
trap cleanup EXIT
hold() {  # holds the locks of the given domains until killed
  bash -c 'for d in "$@"; do exec {fd}>>"$MADER_DOMAIN_LOCKS/$d.lock"; flock -n "$fd" || exit 1; done
           echo ready; exec sleep 600' hold "$@" > "$work/ready" &
  holder=$!
  # 220 flocks from bash take seconds on a loaded machine: up to 30 s.
  for _ in $(seq 600); do [[ -s "$work/ready" ]] && return 0; sleep 0.05; done
  echo "FAIL: the holder did not take its locks" >&2; exit 1
}
all=(); for d in $(seq 10 229); do ((d == 57)) || all+=("$d"); done
hold "${all[@]}"
got="$(bash "$swap" --print-domain)"
[[ "$got" == 57 ]] || { echo "FAIL: expected domain 57, the only free one, got '$got'" >&2; exit 1; }
kill "$holder"; wait "$holder" 2>/dev/null || true; holder=""; : > "$work/ready"
hold $(seq 10 229)
if out="$(bash "$swap" --print-domain 2>&1)"; then
  echo "FAIL: got domain '$out' while every domain was held" >&2; exit 1
fi
grep -q "every DDS domain" <<<"$out" || { echo "FAIL: unexpected error: $out" >&2; exit 1; }
echo "ok: the only free domain was taken, and none when all were held"
