# The MADER paper's 8-agent swap: agents at (+-4, {0, +-4}, 1) and (0, +-4, 1), each to the
# opposite point; boxes of half-size 0.15 m, v_max 1.7 m/s, a_max 6.2 m/s^2.
name: square8
seed: 1
goal_radius: 0.15
timeout: 60
defaults:
  half_extent: [0.15, 0.15, 0.15]
  v_max: [1.7, 1.7, 1.7]
  a_max: [6.2, 6.2, 6.2]
formation: {type: square, agents: 8, radius: 4, z: 1}
