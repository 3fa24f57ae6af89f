# The MADER paper's simulations (Sec. VI; docs/paper.md says what the figures are and reads
# them): Table III (one agent in a corridor of 50-250 obstacles, MINVO, Bernstein and B-spline
# bases, with the agent's 4 intervals and, as corridorN-BASIS6, with 6), Fig. 14/15 (8, 16 and
# 32 agents swapping in a forest of obstacles, on a circle and on a sphere), Table IV (the
# 8-agent square swap) and the demo with other seeds. Every cell at the rate of swap.sh's
# default rule; run k of a cell draws its obstacles from seed S + k - 1 (--seed S, default 1).
# Run: launcher/mader sweep paper --runs K [--only CELL,...] [--seed S]
sweep: paper
title: The MADER paper's simulations, reproduced
runs: 10
seed: 1
about: |
  Our figures, then the paper's in the last columns. What each figure is, which code made
  which rows and how to read them: docs/paper.md. Every cell is K runs of swap.sh at the rate
  of its default rule (the `rate` column says which rate the runs had); means are over the
  runs, `±` is the sample standard deviation (n − 1); times to the goal and the Table IV times
  are over the runs in which every agent reached its goal; `starved runs` counts the runs whose
  agents did not get the CPU they needed (docs/runtime.md, "Compute share").
# The corridor's speed profile, OUT/plots/corridor_speed_<cell>.png (docs/plots.md).
plots: {flags: --corridor, when: "corridor*-*/run*/run.jsonl"}
files:
  config/minvo.yaml: "basis: minvo\nradius: 4\n"
  config/minvo6.yaml: "basis: minvo\nradius: 4\nnum_pol: 6\n"
  config/bernstein.yaml: "basis: bernstein\nradius: 4\n"
  config/bernstein6.yaml: "basis: bernstein\nradius: 4\nnum_pol: 6\n"
  config/bspline.yaml: "basis: bspline\nradius: 4\n"
  config/bspline6.yaml: "basis: bspline\nradius: 4\nnum_pol: 6\n"
vars:
  scenarios: launch-scripts/scenarios
tables:
  - title: "Table III: one agent in the corridor"
    columns: paper-corridor
    extra_columns: [paper stops, paper time s, paper mean vx m/s]
    cells:
      - name: corridor50-minvo
        args: --scenario {scenarios}/paper_corridor50.yaml --seed {seed} --config {out}/config/minvo.yaml
        extra: ["1.1 ± 0.74", "16.62 ± 0.61", "-"]
      - name: corridor50-minvo6
        args: --scenario {scenarios}/paper_corridor50.yaml --seed {seed} --config {out}/config/minvo6.yaml
        extra: ["1.1 ± 0.74", "16.62 ± 0.61", "-"]
      - name: corridor50-bernstein
        args: --scenario {scenarios}/paper_corridor50.yaml --seed {seed} --config {out}/config/bernstein.yaml
        extra: ["5.0 ± 2.0", "19.07 ± 1.08", "-"]
      - name: corridor50-bernstein6
        args: --scenario {scenarios}/paper_corridor50.yaml --seed {seed} --config {out}/config/bernstein6.yaml
        extra: ["5.0 ± 2.0", "19.07 ± 1.08", "-"]
      - name: corridor50-bspline
        args: --scenario {scenarios}/paper_corridor50.yaml --seed {seed} --config {out}/config/bspline.yaml
        extra: ["4.6 ± 2.50", "19.61 ± 1.67", "-"]
      - name: corridor50-bspline6
        args: --scenario {scenarios}/paper_corridor50.yaml --seed {seed} --config {out}/config/bspline6.yaml
        extra: ["4.6 ± 2.50", "19.61 ± 1.67", "-"]
      - name: corridor100-minvo
        args: --scenario {scenarios}/paper_corridor100.yaml --seed {seed} --config {out}/config/minvo.yaml
        extra: ["1 ± 0.94", "17.55 ± 0.98", "4.15"]
      - name: corridor100-minvo6
        args: --scenario {scenarios}/paper_corridor100.yaml --seed {seed} --config {out}/config/minvo6.yaml
        extra: ["1 ± 0.94", "17.55 ± 0.98", "4.15"]
      - name: corridor100-bernstein
        args: --scenario {scenarios}/paper_corridor100.yaml --seed {seed} --config {out}/config/bernstein.yaml
        extra: ["7.4 ± 2.36", "22.59 ± 1.33", "3.23"]
      - name: corridor100-bernstein6
        args: --scenario {scenarios}/paper_corridor100.yaml --seed {seed} --config {out}/config/bernstein6.yaml
        extra: ["7.4 ± 2.36", "22.59 ± 1.33", "3.23"]
      - name: corridor100-bspline
        args: --scenario {scenarios}/paper_corridor100.yaml --seed {seed} --config {out}/config/bspline.yaml
        extra: ["9.0 ± 2.40", "26.17 ± 3.04", "2.79"]
      - name: corridor100-bspline6
        args: --scenario {scenarios}/paper_corridor100.yaml --seed {seed} --config {out}/config/bspline6.yaml
        extra: ["9.0 ± 2.40", "26.17 ± 3.04", "2.79"]
      - name: corridor150-minvo
        args: --scenario {scenarios}/paper_corridor150.yaml --seed {seed} --config {out}/config/minvo.yaml
        extra: ["2.7 ± 1.70", "20.48 ± 2.26", "-"]
      - name: corridor150-minvo6
        args: --scenario {scenarios}/paper_corridor150.yaml --seed {seed} --config {out}/config/minvo6.yaml
        extra: ["2.7 ± 1.70", "20.48 ± 2.26", "-"]
      - name: corridor150-bernstein
        args: --scenario {scenarios}/paper_corridor150.yaml --seed {seed} --config {out}/config/bernstein.yaml
        extra: ["6.5 ± 1.72", "23.23 ± 1.43", "-"]
      - name: corridor150-bernstein6
        args: --scenario {scenarios}/paper_corridor150.yaml --seed {seed} --config {out}/config/bernstein6.yaml
        extra: ["6.5 ± 1.72", "23.23 ± 1.43", "-"]
      - name: corridor150-bspline
        args: --scenario {scenarios}/paper_corridor150.yaml --seed {seed} --config {out}/config/bspline.yaml
        extra: ["9.1 ± 2.31", "26.97 ± 3.24", "-"]
      - name: corridor150-bspline6
        args: --scenario {scenarios}/paper_corridor150.yaml --seed {seed} --config {out}/config/bspline6.yaml
        extra: ["9.1 ± 2.31", "26.97 ± 3.24", "-"]
      - name: corridor200-minvo
        args: --scenario {scenarios}/paper_corridor200.yaml --seed {seed} --config {out}/config/minvo.yaml
        extra: ["4.2 ± 1.87", "22.47 ± 2.19", "-"]
      - name: corridor200-minvo6
        args: --scenario {scenarios}/paper_corridor200.yaml --seed {seed} --config {out}/config/minvo6.yaml
        extra: ["4.2 ± 1.87", "22.47 ± 2.19", "-"]
      - name: corridor200-bernstein
        args: --scenario {scenarios}/paper_corridor200.yaml --seed {seed} --config {out}/config/bernstein.yaml
        extra: ["7.2 ± 2.49", "24.65 ± 2.54", "-"]
      - name: corridor200-bernstein6
        args: --scenario {scenarios}/paper_corridor200.yaml --seed {seed} --config {out}/config/bernstein6.yaml
        extra: ["7.2 ± 2.49", "24.65 ± 2.54", "-"]
      - name: corridor200-bspline
        args: --scenario {scenarios}/paper_corridor200.yaml --seed {seed} --config {out}/config/bspline.yaml
        extra: ["12.1 ± 2.77", "32.69 ± 4.61", "-"]
      - name: corridor200-bspline6
        args: --scenario {scenarios}/paper_corridor200.yaml --seed {seed} --config {out}/config/bspline6.yaml
        extra: ["12.1 ± 2.77", "32.69 ± 4.61", "-"]
      - name: corridor250-minvo
        args: --scenario {scenarios}/paper_corridor250.yaml --seed {seed} --config {out}/config/minvo.yaml
        extra: ["8.1 ± 3.45", "27.78 ± 3.83", "-"]
      - name: corridor250-minvo6
        args: --scenario {scenarios}/paper_corridor250.yaml --seed {seed} --config {out}/config/minvo6.yaml
        extra: ["8.1 ± 3.45", "27.78 ± 3.83", "-"]
      - name: corridor250-bernstein
        args: --scenario {scenarios}/paper_corridor250.yaml --seed {seed} --config {out}/config/bernstein.yaml
        extra: ["8.4 ± 2.80", "27.94 ± 4.16", "-"]
      - name: corridor250-bernstein6
        args: --scenario {scenarios}/paper_corridor250.yaml --seed {seed} --config {out}/config/bernstein6.yaml
        extra: ["8.4 ± 2.80", "27.94 ± 4.16", "-"]
      - name: corridor250-bspline
        args: --scenario {scenarios}/paper_corridor250.yaml --seed {seed} --config {out}/config/bspline.yaml
        extra: ["14.10 ± 4.09", "39.81 ± 9.76", "-"]
      - name: corridor250-bspline6
        args: --scenario {scenarios}/paper_corridor250.yaml --seed {seed} --config {out}/config/bspline6.yaml
        extra: ["14.10 ± 4.09", "39.81 ± 9.76", "-"]
  - title: "Fig. 14/15: swaps in the forest (circle and sphere)"
    about: |
      Stops per agent (Sec. VI-B). The circle figures are two in the paper's text (0.188 and
      1.5, read as 16 and 32 agents); the one for 8 agents is not legible.
    columns: paper-swarm
    extra_columns: [paper stops per agent]
    cells:
      - {name: circle8, args: "--scenario {scenarios}/paper_circle8.yaml --seed {seed}", extra: ["-"]}
      - {name: circle16, args: "--scenario {scenarios}/paper_circle16.yaml --seed {seed}", extra: ["0.188"]}
      - {name: circle32, args: "--scenario {scenarios}/paper_circle32.yaml --seed {seed}", extra: ["1.5"]}
      - {name: sphere8, args: "--scenario {scenarios}/paper_sphere8.yaml --seed {seed}", extra: ["0.125"]}
      - {name: sphere16, args: "--scenario {scenarios}/paper_sphere16.yaml --seed {seed}", extra: ["0.125"]}
      - {name: sphere32, args: "--scenario {scenarios}/paper_sphere32.yaml --seed {seed}", extra: ["1.0"]}
  - title: "Table IV: the 8-agent square swap"
    about: MADER's row of the paper's Table IV in the last columns.
    columns: paper-square
    extra_columns: [paper t1st start, paper tlast start, paper t1st end, paper total s, paper distance m, paper safety ratio]
    cells:
      - name: square8
        args: --scenario {scenarios}/square8.yaml
        extra: ["0.550", "2.468", "7.975", "10.262", "82.487", "1.577"]
  - title: The demo with other seeds
    columns: paper-seeds
    cells:
      - {name: demo-seeds, args: "--scenario {scenarios}/demo.yaml --seed {seed}"}
