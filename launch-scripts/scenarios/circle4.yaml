# 4 agents on a circle of radius 3 swap places through two trefoil obstacles in the middle.
name: circle4
seed: 1
goal_radius: 0.15
timeout: 60
defaults:
  half_extent: [0.15, 0.15, 0.15]
  v_max: [1.7, 1.7, 1.7]
  a_max: [6.2, 6.2, 6.2]
formation: {type: circle, agents: 4, radius: 3, z: 1}
obstacles:
  dynamic:
    # Orbits stay within 2.6 m of the centre (box included), inside the circle of starts.
    - {id: 0, type: trefoil, scale: 0.5, slower: 2.0, phi: 0.0, offset: [0, 0, 1], half_extent: [0.4, 0.4, 0.4]}
    - {id: 1, type: trefoil, scale: 0.4, slower: -2.5, phi: 1.5, offset: [0.8, -0.6, 1], half_extent: [0.4, 0.4, 0.4]}
