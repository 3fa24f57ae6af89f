# The safety cells (docs/safety.md): agents among pillars and moving obstacles, at rate 1 (on a
# small machine the agents are starved of CPU there) and at lower rates, and the free-space
# swaps; each run checked by the monitor's dense sampling (collisions, workspace violations).
# Run: launcher/mader sweep safety [--runs K] [--only CELL,...]
sweep: safety
title: Safety cells
runs: 10
about: |
  Each run its own seed (the run number) where the world is drawn; rate 1 and below; every run
  checked by the monitor's dense sampling of what was flown against the obstacles' true
  motion, every agent pair, the pillars and the workspace. "starved runs" is the monitor's
  judgement (docs/runtime.md, "Compute share"). clutter12-default and sphere16-r0.5 are at
  swap.sh's default rate rule and at 0.5. What the figures mean: docs/safety.md.
columns: safety
cells:
  - {name: clutter12-r1, args: "--agents 12 --formation circle --radius 8 --obstacles 12 --static 8 --seed {run} --timeout 120 --rate 1"}
  - {name: clutter12-default, args: "--agents 12 --formation circle --radius 8 --obstacles 12 --static 8 --seed {run} --timeout 90"}
  - {name: sphere16-r1, args: "--agents 16 --formation sphere --radius 6 --obstacles 6 --seed {run} --timeout 120 --rate 1"}
  - {name: sphere16-r0.5, args: "--agents 16 --formation sphere --radius 6 --obstacles 6 --seed {run} --timeout 90 --rate 0.5"}
  - {name: demo-r1, args: "--scenario launch-scripts/scenarios/demo.yaml --rate 1"}
  - {name: square8-r1, args: "--scenario launch-scripts/scenarios/square8.yaml --rate 1"}
  - {name: circle10-r1, args: "--scenario launch-scripts/scenarios/circle10.yaml --rate 1"}
