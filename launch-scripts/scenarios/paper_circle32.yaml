# The MADER paper's circle world (Fig. 14) with 32 agents: the forest of the paper's
# generator, 50 obstacles (25 dynamic trefoils; of the 25 "static" ones, 13 vertical poles that
# do not move and 12 horizontal bars that move up and down), generated from `seed`. The
# paper's volume (trefoil centres in the cube x, y, z in [-6, 6]) is raised by 7 m so that it
# sits above the floor: the cube is z in [1, 13], and the agents fly at its mid height z = 7 on
# a circle of radius 14, each to the antipode. No obstacle can come within 0.3 m of a start or
# goal box (the trefoils reach |x|, |y| <= 9.3 m, the bars |y| <= 9 m), so no draw is
# rejected and the distributions are exactly the paper's. docs/scenarios.md, "The paper's worlds".
name: paper_circle32
seed: 1
goal_radius: 0.15
timeout: 120
defaults:
  half_extent: [0.15, 0.15, 0.15]
  v_max: [1.7, 1.7, 1.7]
  a_max: [6.2, 6.2, 6.2]
formation: {type: circle, agents: 32, radius: 14, z: 7}
obstacles:
  random_groups:
    # Dynamic: trefoils, 0.6 m cubes, s = 1, k = 1.2, centres in the 12 m cube.
    - {kind: trefoil, count: 25, region: {min: [-6, -6, 1], max: [6, 6, 13]},
       half_extent: [0.3, 0.3, 0.3], scale: 1.0, slower: 1.2}
    # Static, half of them: vertical poles 0.4 x 0.4 x 6 m, not moving.
    - {kind: pillar, count: 13, region: {min: [-7, -7, 1], max: [7, 7, 13]},
       half_extent: [0.2, 0.2, 3]}
    # Static, the other half: horizontal bars 0.4 x 4 x 0.4 m moving up and down
    # (z = -2 sin(t + phi) + z0, z0 in [-3, 3] raised by 7).
    - {kind: updown, count: 12, region: {min: [-7, -7, 4], max: [7, 7, 10]},
       half_extent: [0.2, 2, 0.2], amplitude: 2, slower: 1}
  octomap_resolution: 0.1
# Floor z = 0; the ceiling 2 m above the cube (the poles reach higher, out of the agents' way).
workspace: {min: [-inf, -inf, 0], max: [inf, inf, 15]}
