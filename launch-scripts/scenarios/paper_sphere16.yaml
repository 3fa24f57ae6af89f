# The MADER paper's sphere world (Fig. 15) with 16 agents: the paper's forest generator at 70
# obstacles, 18 vertical poles that do not move (static) and 52 dynamic obstacles (35 trefoils
# and 17 horizontal bars moving up and down), generated from `seed`. The agents are on a sphere
# of radius 16 (Fibonacci lattice) centred at (0, 0, 17), each to the antipode; the paper's
# volume (trefoil centres in the cube x, y, z in [-6, 6]) is raised by 17 m to the sphere's
# centre, so the whole sphere is above the floor (its bottom at z = 1). No obstacle can come
# within 0.3 m of a start or goal box (the farthest corner an obstacle box can reach is 15.0 m
# from the centre), so no draw is rejected. docs/scenarios.md, "The paper's worlds".
name: paper_sphere16
seed: 1
goal_radius: 0.15
timeout: 120
defaults:
  half_extent: [0.15, 0.15, 0.15]
  v_max: [1.7, 1.7, 1.7]
  a_max: [6.2, 6.2, 6.2]
formation: {type: sphere, agents: 16, radius: 16, z: 1}
obstacles:
  random_groups:
    # Dynamic: trefoils, 0.6 m cubes, s = 1, k = 1.2, centres in the 12 m cube.
    - {kind: trefoil, count: 35, region: {min: [-6, -6, 11], max: [6, 6, 23]},
       half_extent: [0.3, 0.3, 0.3], scale: 1.0, slower: 1.2}
    # Static: vertical poles 0.4 x 0.4 x 6 m, not moving.
    - {kind: pillar, count: 18, region: {min: [-7, -7, 11], max: [7, 7, 23]},
       half_extent: [0.2, 0.2, 3]}
    # Dynamic: horizontal bars 0.4 x 4 x 0.4 m moving up and down
    # (z = -2 sin(t + phi) + z0, z0 in [-3, 3] raised by 17).
    - {kind: updown, count: 17, region: {min: [-7, -7, 14], max: [7, 7, 20]},
       half_extent: [0.2, 2, 0.2], amplitude: 2, slower: 1}
  octomap_resolution: 0.1
