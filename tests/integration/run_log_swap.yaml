# run_log_integration: 3 agents on a circle of radius 2.5 swap places in free space. The two
# dynamic obstacles (one of each moving type) stay far outside the circle: they are there so
# that the log holds their true motion and both model spellings, not to get in the way.
name: run_log_swap
seed: 1
goal_radius: 0.15
timeout: 40
formation: {type: circle, agents: 3, radius: 2.5, z: 1}
obstacles:
  dynamic:
    - {id: 0, type: updown, center: [0, 7, 1], amplitude: 0.5, period: 4.0, phase: 0.3, half_extent: [0.3, 0.3, 0.3]}
    - {id: 1, type: trefoil, scale: 0.3, slower: 2.0, phi: 0.0, offset: [-7, -7, 1], half_extent: [0.3, 0.3, 0.3]}
