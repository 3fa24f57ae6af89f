# The MADER paper's corridor (Table III, Fig. 10) with 100 obstacles: one agent flies along x from
# (0, 0, 1.5) to (75, 0, 1.5) through the 73 m x 4 m x 3 m corridor (walls y = +-2, floor z = 0,
# ceiling z = 3). Obstacles as the paper's generator draws them from `seed`: 65% dynamic trefoils
# (65), 35% poles moving up and down (13 vertical, 22 horizontal). Agent: v_max 5 m/s and a_max
# (20, 20, 9.6) m/s^2 as in the paper; half-extent 0.15 m (the paper gives no size for its
# corridor drone). The paper's planning sphere has radius r = 4 m, which is the agent's default
# (the agent setting `radius`: `--radius`, or `radius:` in its config). Draws that would come
# within 0.3 m of the start or goal box at any time are redrawn. docs/scenarios.md, "The paper's
# worlds".
name: paper_corridor100
seed: 1
goal_radius: 0.15
timeout: 60
defaults:
  half_extent: [0.15, 0.15, 0.15]
  v_max: [5, 5, 5]
  a_max: [20, 20, 9.6]
agents:
  - {id: 0, start: [0, 0, 1.5], goal: [75, 0, 1.5]}
obstacles:
  random_groups:
    # Dynamic: trefoils, 0.8 m cubes, s = 1, k = 1.1.
    - {kind: trefoil, count: 65, region: {min: [2, -3, 1], max: [75, 3, 2]},
       half_extent: [0.4, 0.4, 0.4], scale: 1.0, slower: 1.1}
    # Vertical poles 0.4 x 0.4 x 4 m, centre z = 2, z = -sin(t + phi) + 2.
    - {kind: updown, count: 13, region: {min: [1, -4, 2], max: [76, 4, 2]},
       half_extent: [0.2, 0.2, 2], amplitude: 1, slower: 1}
    # Horizontal bars 0.4 x 8 x 0.4 m across the corridor, z = -sin(t + phi) + z0, z0 in [0, 3].
    - {kind: updown, count: 22, region: {min: [1, -4, 0], max: [76, 4, 3]},
       half_extent: [0.2, 4, 0.2], amplitude: 1, slower: 1}
workspace: {min: [-inf, -2, 0], max: [inf, 2, 3]}
