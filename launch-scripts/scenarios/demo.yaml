# The demo: 8 agents on a circle of radius 6 swap places among 4 random trefoil obstacles and
# 4 pillars (generated from `seed`, clear of every start and goal).
name: demo
seed: 4
goal_radius: 0.15
timeout: 90
defaults:
  half_extent: [0.15, 0.15, 0.15]
  v_max: [1.7, 1.7, 1.7]
  a_max: [6.2, 6.2, 6.2]
formation: {type: circle, agents: 8, radius: 6, z: 1}
obstacles:
  random: {dynamic: 4, pillars: 4, radius: 5}
  octomap_resolution: 0.1
