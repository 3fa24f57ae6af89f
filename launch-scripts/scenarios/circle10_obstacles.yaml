# 10 agents on a circle of radius 10 with 10 random trefoil obstacles (0.8 m boxes) in the
# disc of radius 8, all clear of the starts and goals.
name: circle10_obstacles
seed: 1
goal_radius: 0.15
timeout: 120
defaults:
  half_extent: [0.15, 0.15, 0.15]
  v_max: [1.7, 1.7, 1.7]
  a_max: [6.2, 6.2, 6.2]
formation: {type: circle, agents: 10, radius: 10, z: 1}
obstacles:
  random: {dynamic: 10, pillars: 0, radius: 10}
