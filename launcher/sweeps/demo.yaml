# The demo's world (launch-scripts/scenarios/demo.yaml) at its own seed, 10 runs at the demo's
# rate (0.5 on 2 cores): the swap columns. Run: launcher/mader sweep demo [--runs K]
# (Before the launcher: bash launch-scripts/sweep.sh --runs 10 --out out/demo10 --label demo --
#  --scenario launch-scripts/scenarios/demo.yaml --rate 0.5.)
sweep: demo
title: The demo, 10 runs
runs: 10
about: |
  The demo's world at its own seed (every run the same world), rate 0.5. Completion is the time
  when the last agent is at its goal and at rest; compute is one replanning iteration.
columns: swap
cells:
  - {name: demo, args: --scenario launch-scripts/scenarios/demo.yaml --rate 0.5}
