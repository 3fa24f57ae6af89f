#!/usr/bin/env bash
# The replay page in a real browser (ctest replay_browser):
#   replay_browser.sh REPLAY_FIXTURE MADER_REPLAY WORKDIR
# Writes a synthetic robust-mode run log (tests/replay_fixture.hpp, no DDS), runs mader-replay on
# it, opens WORKDIR/replay.html#t=5 in headless chromium from the file system (no network: the
# resolver maps every host to nothing and background networking is off), reads the DOM
# (--dump-dom) and a screenshot (kept as WORKDIR/replay.png), and checks them with
# replay_check.py: no script error, the time shown is 5.00 s, each agent's colour where its
# position at t = 5 projects in the top view and not where it was at t = 1; #t=99 and #t=abc are
# reported in #errors; and replay_interact.py clicks, presses keys, plays, pauses and drags (the
# DevTools protocol over a pipe). Fails (exit 1) when chromium is missing. Every chromium runs in
# a process group of its own, ended on exit.
set -euo pipefail
fixture="${1:?usage: replay_browser.sh REPLAY_FIXTURE MADER_REPLAY WORKDIR}"
replay="${2:?usage: replay_browser.sh REPLAY_FIXTURE MADER_REPLAY WORKDIR}"
work="${3:?usage: replay_browser.sh REPLAY_FIXTURE MADER_REPLAY WORKDIR}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
T=5 T_OTHER=1

browser="$(command -v chromium || true)"
[[ -n "$browser" ]] || { echo "replay_browser.sh: FAILED: chromium is not installed (launch-scripts/deps.sh installs it)" >&2; exit 1; }
py=/usr/bin/python3
[[ -x "$py" ]] || py="$(command -v python3 || true)"
[[ -n "$py" ]] || { echo "replay_browser.sh: FAILED: no python3" >&2; exit 1; }

rm -rf "$work"
mkdir -p "$work"
"$fixture" "$work" "$T" "$T_OTHER" > "$work/positions.txt"
"$replay" "$work"
[[ -s "$work/replay.html" ]] || { echo "replay_browser.sh: FAILED: no replay.html" >&2; exit 1; }

# Chromium's crash handlers leave its process group (they call setsid); they
# are found by the HOME this script gives chromium (their database is under it).
home="$work/home"
mkdir -p "$home"
ours() {
  local d p
  for d in /proc/[0-9]*; do
    p="${d#/proc/}"
    [[ "$p" != "$$" ]] && tr '\0' ' ' < "$d/cmdline" 2>/dev/null | grep -qF -- "$home/" && echo "$p"
  done
  return 0
}
group="" driver=""
cleanup() {
  if [[ -n "$driver" ]]; then
    kill -TERM "$driver" 2>/dev/null || true  # it ends its chromium
    wait "$driver" 2>/dev/null || true
    driver=""
  fi
  if [[ -n "$group" ]]; then
    kill -TERM -- "-$group" 2>/dev/null || true
    sleep 0.2
    kill -KILL -- "-$group" 2>/dev/null || true
    wait "$group" 2>/dev/null || true
    group=""
  fi
  local p
  for p in $(ours); do kill -KILL "$p" 2>/dev/null || true; done
}
trap cleanup EXIT
trap 'echo "replay_browser.sh: interrupted" >&2; exit 130' INT TERM

flags=(--headless --no-sandbox --disable-gpu --no-first-run --no-default-browser-check
       --disable-background-networking --disable-component-update --disable-sync
       --disable-extensions --disable-default-apps --disable-breakpad --metrics-recording-only
       --disable-dev-shm-usage
       "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE localhost" --hide-scrollbars
       --force-device-scale-factor=1 --window-size=1320,1200 --virtual-time-budget=3000
       "--user-data-dir=$work/profile")
url="file://$work/replay.html#t=$T"
# run_browser OUT ARGS...: chromium ARGS in a process group of its own, stdout to OUT, at most 90 s.
run_browser() {
  local out="$1"; shift
  HOME="$home" XDG_CONFIG_HOME="$home/.config" XDG_CACHE_HOME="$home/.cache" \
    setsid "$browser" "${flags[@]}" "$@" > "$out" 2>> "$work/chromium.err" &
  group=$!
  local waited=0
  while kill -0 "$group" 2>/dev/null; do
    if ((waited >= 900)); then echo "replay_browser.sh: FAILED: chromium did not finish in 90 s" >&2; exit 1; fi
    sleep 0.1
    waited=$((waited + 1))
  done
  local rc=0
  wait "$group" || rc=$?
  kill -KILL -- "-$group" 2>/dev/null || true  # anything of it still alive
  group=""
  ((rc == 0)) || { echo "replay_browser.sh: FAILED: chromium exited $rc (see $work/chromium.err)" >&2; exit 1; }
}
run_browser "$work/dom.html" --dump-dom "$url"
run_browser "$work/screenshot.out" "--screenshot=$work/replay.png" "$url"
[[ -s "$work/replay.png" ]] || { echo "replay_browser.sh: FAILED: no screenshot" >&2; exit 1; }
echo "replay_browser.sh: screenshot $work/replay.png"
"$py" "$here/replay_check.py" "$work/dom.html" "$work/replay.png" "$work/positions.txt" "$T" "$T_OTHER"
# Bad hashes are said in #errors: a time outside the window (shown at its end), and no number.
run_browser "$work/dom_late.html" --dump-dom "file://$work/replay.html#t=99"
grep -q '<div id="errors">#t=99 is outside the run.s window \[0, 10\] s; shown at the nearest end</div>' "$work/dom_late.html" ||
  { echo "replay_browser.sh: FAILED: #t=99 is not reported in #errors" >&2; exit 1; }
grep -q '<span id="time" data-t="10">t = 10.00 s</span>' "$work/dom_late.html" ||
  { echo "replay_browser.sh: FAILED: #t=99 is not shown at the end, t = 10 s" >&2; exit 1; }
run_browser "$work/dom_bad.html" --dump-dom "file://$work/replay.html#t=abc"
grep -q '<div id="errors">#t=abc: expected a time in seconds</div>' "$work/dom_bad.html" ||
  { echo "replay_browser.sh: FAILED: #t=abc is not reported in #errors" >&2; exit 1; }
# What a user does (clicks, keys, play and pause, a drag), over the DevTools pipe.
"$py" "$here/replay_interact.py" "$browser" "$work/replay.html" "$home" &
driver=$!
rc=0
wait "$driver" || rc=$?
driver=""
((rc == 0)) || { echo "replay_browser.sh: FAILED: the page's controls (see above)" >&2; exit 1; }
echo "replay_browser.sh: ok"
