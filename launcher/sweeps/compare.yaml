# Two checkouts side by side: the same cells, run after run alternating between them (so both
# see the same machine), one row per cell and checkout in the swap and the fault columns.
# Run: launcher/mader sweep compare --other DIR [--runs K] [--only CELL,...]
# DIR is another checkout of the project, built (DIR/build); its own launch-scripts/swap.sh
# runs its runs. More runs later: a larger --runs keeps the runs done.
sweep: compare
title: Two checkouts side by side
runs: 3
trees: [other, this]
about: |
  "this" is the checkout the launcher runs from, "other" the one given with --other. Every
  cell at rate 1; the fault cells are robust mode as in the faults sweep, seed = run number.
vars:
  base: --agents 10 --formation circle --radius 10 --seed {run} --timeout 60 --rate 1
tables:
  - columns: [swap, faults]
    cells:
      - {name: square8, args: "--scenario launch-scripts/scenarios/square8.yaml --rate 1"}
      - {name: circle10, args: "--scenario launch-scripts/scenarios/circle10.yaml --rate 1"}
      - {name: circle10dyn, args: "--agents 10 --formation circle --radius 10 --obstacles 10 --seed {run} --timeout 120 --rate 1"}
      - {name: crash-robust, args: "{base} --mode robust --kill 3@4 --restart 3@7"}
      - {name: loss30-robust, args: "{base} --mode robust --loss 0.3"}
      - {name: partition-robust, args: "{base} --mode robust --partition 0,1,2,3,4@3-5"}
