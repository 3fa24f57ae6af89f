#include "mader/octopus.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <queue>
#include <unordered_set>

#include "mader/cheap_separation.hpp"

namespace mader {

namespace {

struct Node {
  Vec3 q;
  Vec3 v_prev;  // B-spline velocity control point v_{l-1} that led here
  int level;    // l: this node is q_l
  int parent;
  double g;
};

struct VoxelKey {
  long x, y, z;
  int level;
  bool operator==(const VoxelKey& o) const {
    return x == o.x && y == o.y && z == o.z && level == o.level;
  }
};
struct VoxelHash {
  size_t operator()(const VoxelKey& k) const {
    size_t h = static_cast<size_t>(k.x) * 73856093u;
    h ^= static_cast<size_t>(k.y) * 19349663u;
    h ^= static_cast<size_t>(k.z) * 83492791u;
    h ^= static_cast<size_t>(k.level) * 2654435761u;
    return h;
  }
};

// Position points of interval j for the control points qj..qj+3.
Mat34 intervalPoints(const SplineMaps& maps, int j, const Vec3* q4) {
  Mat34 Q;
  for (int m = 0; m < 4; ++m) Q.col(m) = q4[m];
  return Q * maps.pos[j];
}

}  // namespace

const char* toString(Rejection r) {
  switch (r) {
    case Rejection::kSampleSphere: return "sample_sphere";
    case Rejection::kNodeSphere: return "node_sphere";
    case Rejection::kSphereBasis: return "sphere_basis";
    case Rejection::kVelocity: return "velocity";
    case Rejection::kAccelEmpty: return "accel_empty";
    case Rejection::kSepAgent: return "sep_agent";
    case Rejection::kSepObstacle: return "sep_obstacle";
    case Rejection::kSepStatic: return "sep_static";
    case Rejection::kSepUnknown: return "sep_unknown";
    case Rejection::kRestAgent: return "rest_agent";
    case Rejection::kRestObstacle: return "rest_obstacle";
    case Rejection::kRestStatic: return "rest_static";
    case Rejection::kRestUnknown: return "rest_unknown";
    case Rejection::kVoxel: return "voxel";
    case Rejection::kNodeCap: return "node_cap";
    case Rejection::kLittleProgress: return "little_progress";
    case Rejection::kTimedOut: return "timed_out";
    case Rejection::kExhausted: return "exhausted";
    case Rejection::kWorkspace: return "workspace";
    case Rejection::kCount: break;
  }
  return "unknown";
}

SearchResult octopusSearch(const SearchProblem& p, const SearchOptions& o, double budget_s,
                           SeparatorLP* lp) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  const auto deadline = t_start + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(std::max(0.0, budget_s)));
  const int M = p.num_pol;
  const int n = M + 2;
  const SplineMaps maps(M, p.dt, p.basis);
  const long solves0 = lp->numSolves();

  SearchResult res;
  SearchRejections& rej = res.rejections;
  res.q.assign(n + 1, p.q2);
  res.q[0] = p.q0;
  res.q[1] = p.q1;

  std::vector<Node> nodes;
  nodes.reserve(4096);
  const Vec3 v1 = (p.q2 - p.q1) / maps.velocityStep(1);
  nodes.push_back({p.q2, v1, 2, -1, 0.0});
  using Entry = std::pair<double, int>;  // (f, node index)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  open.push({o.bias * (p.q2 - p.goal).norm(), 0});

  // Voxel edge (condition 5): a fraction of the smallest position step between samples.
  double spacing = 1e300;
  for (int k = 0; k < 3; ++k) {
    const int s = std::max(2, o.samples[k]);
    spacing = std::min(spacing, maps.velocityStep(3) * 2.0 * p.v_max[k] / (s - 1));
  }
  const double voxel = std::max(1e-6, o.voxel_fraction * spacing);
  std::unordered_set<VoxelKey, VoxelHash> taken;

  // Control points q_{l-3}..q_l of the path ending at node `idx` (levels <= 2 are fixed).
  auto lastFour = [&](int idx, Vec3* out) {
    int l = nodes[idx].level;
    int cur = idx;
    for (int k = 3; k >= 0; --k, --l) {
      if (l >= 2 && cur >= 0) {
        out[k] = nodes[cur].q;
        cur = nodes[cur].parent;
      } else {
        out[k] = l == 1 ? p.q1 : p.q0;
      }
    }
  };
  // Limits of the optimizer (velocity on the basis velocity points, the sphere on the basis
  // position points), checked on every completed interval so that a complete path is a
  // feasible point of the optimization problem, not just a collision-free one.
  const Vec3 v_lim = p.v_max * (1.0 - o.limit_margin);
  const Vec3 a_lim = p.a_max * (1.0 - o.limit_margin);
  const double r_lim = p.radius * (1.0 - o.limit_margin);
  auto withinLimits = [&](int j, const Vec3* q4) {
    Mat34 Q;
    for (int m = 0; m < 4; ++m) Q.col(m) = q4[m];
    const Mat34 P = Q * maps.pos[j];
    for (int k = 0; k < 4; ++k)
      if ((P.col(k) - p.center).norm() > r_lim) return ++rej[Rejection::kSphereBasis], false;
    const Mat33 V = Q * maps.vel[j];
    for (int k = 0; k < 3; ++k)
      if ((V.col(k).cwiseAbs().array() > v_lim.array()).any())
        return ++rej[Rejection::kVelocity], false;
    return true;
  };
  // The counter of a separation failure against set i of interval j (`rest`: the checks of
  // conditions 2 and 3 at the last level).
  auto sepRejection = [&](int j, size_t i, bool rest) {
    using K = SearchProblem::HullKind;
    const K k = j < static_cast<int>(p.kinds.size()) && i < p.kinds[j].size() ? p.kinds[j][i]
                                                                               : K::kUnknown;
    switch (k) {
      case K::kAgent: return rest ? Rejection::kRestAgent : Rejection::kSepAgent;
      case K::kDynamicObstacle: return rest ? Rejection::kRestObstacle : Rejection::kSepObstacle;
      case K::kStatic: return rest ? Rejection::kRestStatic : Rejection::kSepStatic;
      case K::kUnknown: break;
    }
    return rest ? Rejection::kRestUnknown : Rejection::kSepUnknown;
  };
  // Before an LP, two tests that prove separability on their own (see cheapSeparation.hpp):
  // the plane the last LP found for the same set, and separating axes (x, y, z, centroids).
  // The set that failed last in an interval is tried first: most rejected nodes fail there.
  const int nh_all = static_cast<int>(p.hulls.size());
  std::vector<std::vector<HullBounds>> bounds(nh_all);
  std::vector<std::vector<Plane>> last_plane(nh_all);
  std::vector<std::vector<char>> has_plane(nh_all);
  std::vector<int> last_failed(nh_all, 0);
  for (int j = 0; j < nh_all; ++j) {
    for (const Points3* C : p.hulls[j]) bounds[j].push_back(hullBounds(*C));
    last_plane[j].resize(p.hulls[j].size());
    has_plane[j].assign(p.hulls[j].size(), 0);
  }
  // The workspace on the basis position points of interval j (boundaries inclusive).
  auto insideWorkspace = [&](int j, const Vec3* q4) {
    Mat34 Q;
    for (int m = 0; m < 4; ++m) Q.col(m) = q4[m];
    const Mat34 P = Q * maps.pos[j];
    for (int k = 0; k < 4; ++k)
      if (!p.workspace.containsBox(P.col(k), Vec3::Zero())) return false;
    return true;
  };
  auto separableFromAll = [&](int j, const Vec3* q4, bool rest = false) {
    if (j < M && !insideWorkspace(j, q4)) return ++rej[Rejection::kWorkspace], false;
    if (j < M && !withinLimits(j, q4)) return false;
    if (j >= nh_all) return true;
    const Mat34 V = intervalPoints(maps, j, q4);
    const int count = static_cast<int>(p.hulls[j].size());
    for (int t = 0; t < count; ++t) {
      const int i = t == 0 ? last_failed[j] : (t <= last_failed[j] ? t - 1 : t);
      if (has_plane[j][i] && planeKeepsBelow(last_plane[j][i], V)) continue;
      if (axisSeparates(bounds[j][i], *p.hulls[j][i], V)) continue;
      Plane pl;
      if (!lp->separate(*p.hulls[j][i], V, &pl)) {
        last_failed[j] = i;
        return ++rej[sepRejection(j, static_cast<size_t>(i), rest)], false;
      }
      last_plane[j][i] = pl;
      has_plane[j][i] = 1;
    }
    return true;
  };

  const double start_dist = (p.q2 - p.goal).norm();
  int best_complete = -1;
  double best_complete_dist = 1e300;
  int best_any = -1;
  double best_any_dist = 1e300;

  while (!open.empty()) {
    if (Clock::now() > deadline) {
      res.timed_out = true;
      break;
    }
    const int idx = open.top().second;
    open.pop();
    const Node node = nodes[idx];  // copy: `nodes` may grow below
    const int l = node.level;
    ++res.nodes_expanded;
    if (l >= 3) {
      if ((node.q - p.center).norm() > p.radius) {  // condition 4
        ++rej[Rejection::kNodeSphere];
        continue;
      }
      Vec3 q4[4];
      lastFour(idx, q4);
      if (!separableFromAll(l - 3, q4)) continue;  // condition 1
      if (l == n - 2) {                             // conditions 2 and 3
        const Vec3 a[4] = {q4[1], q4[2], node.q, node.q};
        const Vec3 b[4] = {q4[2], node.q, node.q, node.q};
        const Vec3 rest[4] = {node.q, node.q, node.q, node.q};
        if (!p.rest_workspace.containsBox(node.q, Vec3::Zero())) {  // the rest point
          ++rej[Rejection::kWorkspace];
          continue;
        }
        if (!separableFromAll(n - 4, a, true) || !separableFromAll(n - 3, b, true) ||
            !separableFromAll(M, rest, true)) {
          continue;
        }
      }
      res.found_any = true;
      const double dist = (node.q - p.goal).norm();
      if (dist < best_any_dist) {
        best_any_dist = dist;
        best_any = idx;
      }
      if (l == n - 2) {
        if (dist < best_complete_dist) {
          best_complete_dist = dist;
          best_complete = idx;
        }
        if (dist < o.goal_tolerance) {
          res.reached_goal = true;
          break;
        }
        if (o.stop_at_first_complete && dist <= (1.0 - o.min_progress) * start_dist) break;
        ++rej[Rejection::kLittleProgress];
        continue;
      }
    }
    // Velocity samples for v_l: |v_l| <= v_max, |a_{l-1}| <= a_max, and when q_{l+1} is the
    // last free point, |a_{n-3}| <= a_max with v_{n-2} = 0.
    Vec3 lo, hi;
    bool empty = false;
    for (int k = 0; k < 3; ++k) {
      const double dv = a_lim[k] * maps.accelerationStep(l - 1);
      lo[k] = std::max(-v_lim[k], node.v_prev[k] - dv);
      hi[k] = std::min(v_lim[k], node.v_prev[k] + dv);
      if (l + 1 == n - 2) {
        const double vend = a_lim[k] * maps.accelerationStep(n - 3);
        lo[k] = std::max(lo[k], -vend);
        hi[k] = std::min(hi[k], vend);
      }
      if (lo[k] > hi[k]) empty = true;
    }
    if (empty) {  // condition 6
      ++rej[Rejection::kAccelEmpty];
      continue;
    }
    const double step = maps.velocityStep(l);
    // A goal-directed sample besides the grid: the velocity that reaches g in the remaining
    // levels at constant velocity (exactly g at the last level), clipped to the feasible box.
    {
      const int remaining = (n - 2) - l;
      const Vec3 v_goal = ((p.goal - node.q) / (step * remaining)).cwiseMax(lo).cwiseMin(hi);
      const Vec3 q = node.q + step * v_goal;
      if ((q - p.center).norm() > p.radius) {
        ++rej[Rejection::kSampleSphere];
      } else if (static_cast<int>(nodes.size()) >= o.max_nodes) {
        ++rej[Rejection::kNodeCap];
      } else {
        const double g = node.g + (q - node.q).norm();
        nodes.push_back({q, v_goal, l + 1, idx, g});
        open.push({g + o.bias * (q - p.goal).norm(), static_cast<int>(nodes.size()) - 1});
      }
    }
    for (int ix = 0; ix < o.samples[0]; ++ix) {
      for (int iy = 0; iy < o.samples[1]; ++iy) {
        for (int iz = 0; iz < o.samples[2]; ++iz) {
          const int is[3] = {ix, iy, iz};
          Vec3 v;
          for (int k = 0; k < 3; ++k) {
            v[k] = o.samples[k] == 1 ? 0.5 * (lo[k] + hi[k])
                                     : lo[k] + (hi[k] - lo[k]) * is[k] / (o.samples[k] - 1);
          }
          const Vec3 q = node.q + step * v;
          if ((q - p.center).norm() > p.radius) {  // condition 4, early
            ++rej[Rejection::kSampleSphere];
            continue;
          }
          const VoxelKey key{static_cast<long>(std::floor(q.x() / voxel)),
                             static_cast<long>(std::floor(q.y() / voxel)),
                             static_cast<long>(std::floor(q.z() / voxel)), l + 1};
          if (!taken.insert(key).second) {  // condition 5
            ++rej[Rejection::kVoxel];
            continue;
          }
          if (static_cast<int>(nodes.size()) >= o.max_nodes) {
            ++rej[Rejection::kNodeCap];
            continue;
          }
          const double g = node.g + (q - node.q).norm();
          nodes.push_back({q, v, l + 1, idx, g});
          open.push({g + o.bias * (q - p.goal).norm(), static_cast<int>(nodes.size()) - 1});
        }
      }
    }
  }
  if (res.timed_out) ++rej[Rejection::kTimedOut];
  else if (open.empty()) ++rej[Rejection::kExhausted];
  res.nodes_stored = static_cast<long>(nodes.size());
  res.lp_solves = lp->numSolves() - solves0;

  int chosen = best_complete >= 0 ? best_complete : best_any;
  res.complete = best_complete >= 0;
  if (chosen < 0) chosen = 0;
  // Path from the chosen node back to q_2, padded with its last point.
  for (int cur = chosen; cur >= 0; cur = nodes[cur].parent) res.q[nodes[cur].level] = nodes[cur].q;
  for (int k = nodes[chosen].level + 1; k <= n; ++k) res.q[k] = nodes[chosen].q;
  res.distance_to_goal = (res.q[n] - p.goal).norm();

  // Planes for the returned path (recomputed: a handful of LPs).
  const int nh = static_cast<int>(p.hulls.size());
  res.planes.resize(nh);
  res.separable.resize(nh);
  for (int j = 0; j < nh; ++j) {
    const Vec3 rest[4] = {res.q[n], res.q[n], res.q[n], res.q[n]};
    const Points3 V = intervalPoints(maps, j, j < M ? &res.q[j] : rest);
    res.planes[j].resize(p.hulls[j].size());
    res.separable[j].resize(p.hulls[j].size());
    for (size_t i = 0; i < p.hulls[j].size(); ++i) {
      res.separable[j][i] = lp->separate(*p.hulls[j][i], V, &res.planes[j][i]);
    }
  }
  return res;
}

}  // namespace mader
