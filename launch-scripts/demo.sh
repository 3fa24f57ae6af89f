#!/usr/bin/env bash
# The main job: an 8-agent circle swap among dynamic obstacles and static pillars, each agent
# its own process over Cyclone DDS; prints the monitor's report. Installs what it needs (as
# root) and builds first. Extra arguments go to `launcher/mader run` (for example --rate 1). The
# rate is the launcher's default rule (docs/launcher.md, "The rate rule"), not pinned: the demo is
# the first thing run on a new machine, and its run should mean something there.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/launch-scripts/build.sh" >/dev/null
out="$root/out/demo-$(date +%Y%m%d-%H%M%S)"
rc=0
/usr/bin/python3 "$root/launcher/mader" run --scenario "$root/launch-scripts/scenarios/demo.yaml" --out "$out" "$@" || rc=$?
# Where to look at the run (docs/replay.md, docs/plots.md).
echo "demo: report   $out/report.json"
[[ -s "$out/replay.html" ]] && echo "demo: replay   $out/replay.html (open it in a browser)"
for f in "$out"/plots/*.png; do [[ -s "$f" ]] && echo "demo: plot     $f"; done
[[ -s "$out/run.mcap" ]] && echo "demo: Foxglove $out/run.mcap"
exit "$rc"
