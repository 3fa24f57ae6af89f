#!/usr/bin/env bash
# The command line of one program (ctest, one test per program):
#   bad_flags.sh BIN [NUMERIC_FLAG [VECTOR_FLAG]]
# BIN --help exits 0 and lists its flags; an unknown flag exits 2 and names it; with
# NUMERIC_FLAG, the values 3abc, 1e999, nan and an empty one exit 2 with a message that names
# the flag and the value; with VECTOR_FLAG (x,y,z), 1,2 and 1,2,3abc do the same. The values are
# rejected before the program does anything else (no DDS, no files).
set -uo pipefail
bin="${1:-}" num="${2:-}" vec="${3:-}"
[[ -x "$bin" ]] || { echo "usage: bad_flags.sh BIN [NUMERIC_FLAG [VECTOR_FLAG]]" >&2; exit 2; }
name="$(basename "$bin")"
fails=0
fail() { echo "bad_flags.sh $name: FAILED: $*" >&2; fails=$((fails + 1)); }

# expect CODE NEEDLE... -- ARGS...: BIN ARGS exits CODE and its stderr holds every NEEDLE.
expect() {
  local code="$1"; shift
  local needles=()
  while [[ "$1" != "--" ]]; do needles+=("$1"); shift; done
  shift
  local err rc
  err="$(timeout 10 "$bin" "$@" 2>&1 >/dev/null)"
  rc=$?
  [[ $rc -eq $code ]] || fail "'$*' exited $rc, expected $code: $err"
  local n
  for n in "${needles[@]}"; do
    [[ "$err" == *"$n"* ]] || fail "'$*': the message does not say '$n': $err"
  done
}

help="$(timeout 10 "$bin" --help 2>&1)"
rc=$?
[[ $rc -eq 0 ]] || fail "--help exited $rc: $help"
[[ "$help" == *"--help"* ]] || fail "--help does not list the flags: $help"
for f in $num $vec; do
  [[ "$help" == *"$f"* ]] || fail "--help does not list $f"
done
expect 2 "--no-such-flag" -- --no-such-flag
if [[ -n "$num" ]]; then
  for v in 3abc 1e999 nan ""; do
    expect 2 "$num" "'$v'" -- "$num" "$v"
  done
  expect 2 "$num" -- "$num"
fi
if [[ -n "$vec" ]]; then
  expect 2 "$vec" "x,y,z" -- "$vec" 1,2
  expect 2 "$vec" "1,2,3abc" -- "$vec" 1,2,3abc
fi
((fails == 0)) || exit 1
echo "bad_flags.sh $name: ok"
