# Forest: 6 agents on a circle of radius 5 swap places among 12 random pillars and 3 trefoil
# obstacles (generated from `seed`, clear of every start and goal). The pillars reach the
# agents as the static map (OctoMap built at octomap_resolution).
name: forest
seed: 1
goal_radius: 0.15
timeout: 90
defaults:
  half_extent: [0.15, 0.15, 0.15]
  v_max: [1.7, 1.7, 1.7]
  a_max: [6.2, 6.2, 6.2]
formation: {type: circle, agents: 6, radius: 5, z: 1}
obstacles:
  random: {dynamic: 3, pillars: 12, radius: 5}
  octomap_resolution: 0.1
