# The swap figures: the paper's 8-agent square, a 10-agent circle of radius 10 m, and the same
# circle with 10 dynamic obstacles. Run: launcher/mader sweep swaps [--runs K]
sweep: swaps
title: Swap figures
runs: 10
about: |
  Every agent its own process over Cyclone DDS on loopback, simulation rate 1. In the last
  cell the seed (and so the obstacles) is the run number. Completion is the time when the last
  agent is at its goal and at rest; distance is the sum over agents; compute is one replanning
  iteration (search + optimization + check), over every iteration of every run; commit rate
  is committed / all iterations.
notes: |
  The paper's Table IV (MADER, 8-agent square, half-extent 0.15 m, v_max 1.7 m/s,
  a_max 6.2 m/s²): total time 10.262 s, total flight distance 82.487 m.
columns: swap
cells:
  - {name: square8, args: "--scenario launch-scripts/scenarios/square8.yaml --rate 1"}
  - {name: circle10, args: "--scenario launch-scripts/scenarios/circle10.yaml --rate 1"}
  - {name: circle10+10dyn, args: "--agents 10 --formation circle --radius 10 --obstacles 10 --seed {run} --timeout 120 --rate 1"}
