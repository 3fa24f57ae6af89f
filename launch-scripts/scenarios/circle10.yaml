# 10 agents on a circle of radius 10 (the RMADER delay experiments), free space.
name: circle10
seed: 1
goal_radius: 0.15
timeout: 120
defaults:
  half_extent: [0.15, 0.15, 0.15]
  v_max: [1.7, 1.7, 1.7]
  a_max: [6.2, 6.2, 6.2]
formation: {type: circle, agents: 10, radius: 10, z: 1}
