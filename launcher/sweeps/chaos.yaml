# The chaos sweep (docs/faults-design.md, "The chaos sweep"): runs of 10 agents on a circle of
# radius 10 m in robust mode, each under a mix of faults drawn for it from a seeded generator
# (run k's mix is a function of the seed and k alone): delay, jitter, loss, duplication,
# reordering, partitions, kills and restarts, clock offsets, hostile input, dynamic obstacles.
# One delta_DC for the whole sweep, from the bounds of the draws. Each run's world is also run
# once without faults (its world-* cell) for its travel time.
# Run: launcher/mader sweep chaos --runs K --seed S [--only mix4,mix9] [--list]
sweep: chaos
title: Chaos sweep
runs: 100
seed: 1
about: |
  Every agent its own process over Cyclone DDS on loopback, faults injected by the transport
  shim. How the faults and robust mode work: docs/faults-design.md; the fixed cells: the faults
  sweep (results/faults.md).
generator:
  kind: chaos
  agents: 10
  radius: 10
  timeout_s: 90
  # delta_DC's margin over the largest delay a message can see (ms): RMADER's 75 ms, the one the
  # fault cells add to the delay.
  margin_ms: 75
  bounds:
    world_seeds: 4              # the world's seed, 1..4
    obstacles: [1, 3]           # dynamic obstacles (trefoils) when a run has any
    p_obstacles: 0.3
    delay_ms: [0, 300]
    p_jitter: 0.5
    jitter_ms: [10, 50]         # uniform width: extra delay in [0, J)
    loss: [0.0, 0.4]
    p_dup: 0.5
    dup: [0.05, 0.3]
    p_reorder: 0.5
    reorder: [0.05, 0.3]
    reorder_hold_ms: 50         # swap.sh --reorder's hold-back (the shim's default, 0.05 s)
    p_partition: 0.6
    partitions: [1, 2]
    partition_size: [1, 5]      # agents on one side of the cut (the other side is the rest)
    partition_start_s: [1.0, 10.0]
    partition_length_s: [1.0, 4.0]
    p_kill: 0.5
    kills: [1, 3]
    kill_s: [2.0, 10.0]
    restart_after_s: [1.0, 5.0]
    p_clock: 0.5
    clock_agents: [1, 4]
    clock_offset_ms: [-50, 50]
    p_hostile: 0.3
