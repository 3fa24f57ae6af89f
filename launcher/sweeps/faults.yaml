# The fault experiments: MADER mode against robust mode under delays, loss, jitter,
# duplication and reordering, partitions, a crash and restart, clock offsets and hostile input
# (docs/faults-design.md). Run: launcher/mader sweep faults [--runs K] [--only CELL,...]
sweep: faults
title: Fault experiments
runs: 10
about: |
  Every agent its own process over Cyclone DDS on loopback, faults injected by the transport
  shim of broker-free/ on the messages between agents (the netns-* cells: by the kernel,
  network namespaces, iptables NFQUEUE and mader-netq; root). Set-up as RMADER's: 10 agents
  on a circle of radius 10 m, each flying to the antipodal point, every cell at rate 1; in run
  k the seed is k. In robust mode delta_DC is the delay plus 75 ms unless the cell says
  otherwise; the partition-obstacles cells are the 4 agents and 2 trefoils of
  launch-scripts/scenarios/circle4.yaml instead. How the modes and faults work, and what the
  figures mean: docs/faults-design.md.
notes: |
  Anchors (RMADER, 10 agents, 10 m circle, delays 0-300 ms): 100% collision-free trajectories
  for RMADER against 77-97% for MADER and 38-53% for EGO-Swarm.
# The collision-free runs against delay per mode, OUT/plots/faults_delay.png (docs/plots.md).
plots: {flags: --faults, when: "delay*-*/run*/report.json"}
vars:
  base: --agents 10 --formation circle --radius 10 --seed {run} --timeout 60 --rate 1
  clock: >-
    --clock-offset-ms 0=50 --clock-offset-ms 2=-50 --clock-offset-ms 4=50
    --clock-offset-ms 6=-50 --clock-offset-ms 8=50
  circle4: --scenario launch-scripts/scenarios/circle4.yaml --fault-seed {run} --timeout 60 --rate 1
columns: faults
cells:
  - {name: delay0-mader, args: "{base} --mode mader --delay-ms 0"}
  - {name: delay0-robust, args: "{base} --mode robust --delay-ms 0"}
  - {name: delay50-mader, args: "{base} --mode mader --delay-ms 50"}
  - {name: delay50-robust, args: "{base} --mode robust --delay-ms 50"}
  - {name: delay100-mader, args: "{base} --mode mader --delay-ms 100"}
  - {name: delay100-robust, args: "{base} --mode robust --delay-ms 100"}
  - {name: delay200-mader, args: "{base} --mode mader --delay-ms 200"}
  - {name: delay200-robust, args: "{base} --mode robust --delay-ms 200"}
  - {name: delay300-mader, args: "{base} --mode mader --delay-ms 300"}
  - {name: delay300-robust, args: "{base} --mode robust --delay-ms 300"}
  - {name: loss10-mader, args: "{base} --mode mader --loss 0.1"}
  - {name: loss30-mader, args: "{base} --mode mader --loss 0.3"}
  - {name: jitter-mader, args: "{base} --mode mader --delay-ms 50 --jitter-ms 50 --delta-dc-ms 175"}
  - {name: dup-reorder-mader, args: "{base} --mode mader --dup 0.2 --fault reorder=0.2:30ms --delta-dc-ms 105"}
  - {name: partition-mader, args: "{base} --mode mader --partition 0,1,2,3,4@3-5"}
  - {name: crash-mader, args: "{base} --mode mader --kill 3@4 --restart 3@7"}
  - {name: clock50-mader, args: "{base} --mode mader {clock} --delta-dc-ms 175"}
  - {name: hostile-mader, args: "{base} --mode mader --hostile"}
  - {name: loss10-robust, args: "{base} --mode robust --loss 0.1"}
  - {name: loss30-robust, args: "{base} --mode robust --loss 0.3"}
  - {name: jitter-robust, args: "{base} --mode robust --delay-ms 50 --jitter-ms 50 --delta-dc-ms 175"}
  - {name: dup-reorder-robust, args: "{base} --mode robust --dup 0.2 --fault reorder=0.2:30ms --delta-dc-ms 105"}
  - {name: partition-robust, args: "{base} --mode robust --partition 0,1,2,3,4@3-5"}
  - {name: crash-robust, args: "{base} --mode robust --kill 3@4 --restart 3@7"}
  - {name: clock50-robust, args: "{base} --mode robust {clock} --delta-dc-ms 175"}
  - {name: hostile-robust, args: "{base} --mode robust --hostile"}
  # Loss without the agents' republishing of their last messages (every 100 ms by default).
  - {name: loss30-robust-norepublish, args: "{base} --mode robust --loss 0.3 --republish-ms 0"}
  # Robust mode without the acknowledged commit (the delay check alone, as in RMADER).
  - {name: partition-robust-noack, args: "{base} --mode robust --partition 0,1,2,3,4@3-5 --no-ack"}
  - {name: delay300-robust-noack, args: "{base} --mode robust --delay-ms 300 --no-ack"}
  # A 4 s partition of 2 of 4 agents crossing between two trefoils: commits held back while
  # obstacles move (robust mode's emergency commits).
  - {name: partition-obstacles-mader, args: "{circle4} --mode mader --partition 0,1@0.5-4.5"}
  - {name: partition-obstacles-robust, args: "{circle4} --mode robust --partition 0,1@0.5-4.5"}
  # The same faults through the kernel (network namespaces, iptables NFQUEUE, mader-netq; root).
  - {name: netns-delay100-mader, args: "{base} --mode mader --netns --delay-ms 100"}
  - {name: netns-loss10-mader, args: "{base} --mode mader --netns --loss 0.1"}
  - {name: netns-delay100-robust, args: "{base} --mode robust --netns --delay-ms 100"}
  - {name: netns-loss10-robust, args: "{base} --mode robust --netns --loss 0.1"}
