# 8 agents on a sphere of radius 4 centred at (0, 0, 5) (Fibonacci lattice), each to the
# antipode through the centre.
name: sphere8
seed: 1
goal_radius: 0.15
timeout: 60
defaults:
  half_extent: [0.15, 0.15, 0.15]
  v_max: [1.7, 1.7, 1.7]
  a_max: [6.2, 6.2, 6.2]
formation: {type: sphere, agents: 8, radius: 4, z: 1}
