# Two checkouts side by side on the safety cells at rate 1 and the corridor of 100 obstacles
# (6 intervals), run after run alternating between them (so both see the same machine).
# Run: launcher/mader sweep compare-safety --other DIR [--runs K] [--only CELL,...]
sweep: compare-safety
title: Safety cells and the corridor, two checkouts side by side
runs: 2
trees: [other, this]
about: |
  The safety cells at rate 1 and the corridor of 100 obstacles (6 intervals), run after run
  alternating between the two checkouts.
files:
  config/minvo6.yaml: "basis: minvo\nradius: 4\nnum_pol: 6\n"
tables:
  - columns: [swap, safety]
    cells:
      - {name: clutter12-r1, args: "--agents 12 --formation circle --radius 8 --obstacles 12 --static 8 --seed {run} --timeout 120 --rate 1"}
      - {name: demo-r1, args: "--scenario launch-scripts/scenarios/demo.yaml --rate 1"}
      - {name: corridor100-minvo6, args: "--scenario launch-scripts/scenarios/paper_corridor100.yaml --seed {run} --config {out}/config/minvo6.yaml"}
