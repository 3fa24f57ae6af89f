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

namespace {

using Clock = std::chrono::steady_clock;

// One run of the search: the open list, the nodes, the voxels taken and the separation caches.
class Octopus {
 public:
  Octopus(const SearchProblem& p, const SearchOptions& o, SeparatorLP* lp);
  SearchResult run(double budget_s);

 private:
  enum class Visit { kExpand, kSkip, kStop };
  // The checks of a node popped from the open list (conditions 1-4 on the interval it
  // completes, 2 and 3 at the last level) and the bookkeeping of the best paths.
  Visit visit(int idx, const Node& node);
  // Children of the node: the goal-directed sample and the grid of velocity samples.
  void expand(int idx, const Node& node);
  // The box of velocity samples for v_l (false when it is empty, condition 6).
  bool sampleBox(const Node& node, Vec3* lo, Vec3* hi) const;
  void push(int parent, const Node& node, const Vec3& q, const Vec3& v) {
    const double g = node.g + (q - node.q).norm();
    nodes_.push_back({q, v, node.level + 1, parent, g});
    open_.push({g + o_.bias * (q - p_.goal).norm(), static_cast<int>(nodes_.size()) - 1});
  }
  // The returned path (the best complete one, else the best any) and its planes.
  void finish();
  // Control points q_{l-3}..q_l of the path ending at node `idx` (levels <= 2 are fixed).
  void lastFour(int idx, Vec3* out) const;
  // Limits of the optimizer (velocity on the basis velocity points, the sphere on the basis
  // position points), checked on every completed interval so that a complete path is a
  // feasible point of the optimization problem, not just a collision-free one.
  bool withinLimits(int j, const Vec3* q4);
  // The counter of a separation failure against set i of interval j (`rest`: the checks of
  // conditions 2 and 3 at the last level).
  Rejection sepRejection(int j, size_t i, bool rest) const;
  // The workspace on the basis position points of interval j (boundaries inclusive).
  bool insideWorkspace(int j, const Vec3* q4) const;
  bool separableFromAll(int j, const Vec3* q4, bool rest = false);

  const SearchProblem& p_;
  const SearchOptions& o_;
  SeparatorLP* lp_;
  const int M_, n_;
  const SplineMaps maps_;
  const Vec3 v_lim_, a_lim_;
  SearchResult res_;
  SearchRejections& rej_;
  std::vector<Node> nodes_;
  using Entry = std::pair<double, int>;  // (f, node index)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open_;
  double voxel_ = 0.0;
  std::unordered_set<VoxelKey, VoxelHash> taken_;
  // Before an LP, two tests that prove separability on their own (see cheapSeparation.hpp):
  // the plane the last LP found for the same set, and separating axes (x, y, z, centroids).
  // The set that failed last in an interval is tried first: most rejected nodes fail there.
  int nh_all_ = 0;
  std::vector<std::vector<HullBounds>> bounds_;
  std::vector<std::vector<Plane>> last_plane_;
  std::vector<std::vector<char>> has_plane_;
  std::vector<int> last_failed_;
  double start_dist_ = 0.0;
  int best_complete_ = -1;
  double best_complete_dist_ = 1e300;
  int best_any_ = -1;
  double best_any_dist_ = 1e300;
};

Octopus::Octopus(const SearchProblem& p, const SearchOptions& o, SeparatorLP* lp)
    : p_(p),
      o_(o),
      lp_(lp),
      M_(p.num_pol),
      n_(p.num_pol + 2),
      maps_(p.num_pol, p.dt, p.basis),
      v_lim_(p.v_max * (1.0 - o.limit_margin)),
      a_lim_(p.a_max * (1.0 - o.limit_margin)),
      rej_(res_.rejections) {
  res_.q.assign(n_ + 1, p.q2);
  res_.q[0] = p.q0;
  res_.q[1] = p.q1;
  nodes_.reserve(4096);
  const Vec3 v1 = (p.q2 - p.q1) / maps_.velocityStep(1);
  nodes_.push_back({p.q2, v1, 2, -1, 0.0});
  open_.push({o.bias * (p.q2 - p.goal).norm(), 0});
  // Voxel edge (condition 5): a fraction of the smallest position step between samples.
  double spacing = 1e300;
  for (int k = 0; k < 3; ++k) {
    const int s = std::max(2, o.samples[k]);
    spacing = std::min(spacing, maps_.velocityStep(3) * 2.0 * p.v_max[k] / (s - 1));
  }
  voxel_ = std::max(1e-6, o.voxel_fraction * spacing);
  nh_all_ = static_cast<int>(p.hulls.size());
  bounds_.resize(nh_all_);
  last_plane_.resize(nh_all_);
  has_plane_.resize(nh_all_);
  last_failed_.assign(nh_all_, 0);
  for (int j = 0; j < nh_all_; ++j) {
    for (const Points3* C : p.hulls[j]) bounds_[j].push_back(hullBounds(*C));
    last_plane_[j].resize(p.hulls[j].size());
    has_plane_[j].assign(p.hulls[j].size(), 0);
  }
  start_dist_ = (p.q2 - p.goal).norm();
}

void Octopus::lastFour(int idx, Vec3* out) const {
  int l = nodes_[idx].level;
  int cur = idx;
  for (int k = 3; k >= 0; --k, --l) {
    if (l >= 2 && cur >= 0) {
      out[k] = nodes_[cur].q;
      cur = nodes_[cur].parent;
    } else {
      out[k] = l == 1 ? p_.q1 : p_.q0;
    }
  }
}

bool Octopus::withinLimits(int j, const Vec3* q4) {
  const double r_lim = p_.radius * (1.0 - o_.limit_margin);
  Mat34 Q;
  for (int m = 0; m < 4; ++m) Q.col(m) = q4[m];
  const Mat34 P = Q * maps_.pos[j];
  for (int k = 0; k < 4; ++k)
    if ((P.col(k) - p_.center).norm() > r_lim) return ++rej_[Rejection::kSphereBasis], false;
  const Mat33 V = Q * maps_.vel[j];
  for (int k = 0; k < 3; ++k)
    if ((V.col(k).cwiseAbs().array() > v_lim_.array()).any())
      return ++rej_[Rejection::kVelocity], false;
  return true;
}

Rejection Octopus::sepRejection(int j, size_t i, bool rest) const {
  using K = SearchProblem::HullKind;
  const K k = j < static_cast<int>(p_.kinds.size()) && i < p_.kinds[j].size() ? p_.kinds[j][i]
                                                                              : K::kUnknown;
  switch (k) {
    case K::kAgent: return rest ? Rejection::kRestAgent : Rejection::kSepAgent;
    case K::kDynamicObstacle: return rest ? Rejection::kRestObstacle : Rejection::kSepObstacle;
    case K::kStatic: return rest ? Rejection::kRestStatic : Rejection::kSepStatic;
    case K::kUnknown: break;
  }
  return rest ? Rejection::kRestUnknown : Rejection::kSepUnknown;
}

bool Octopus::insideWorkspace(int j, const Vec3* q4) const {
  Mat34 Q;
  for (int m = 0; m < 4; ++m) Q.col(m) = q4[m];
  const Mat34 P = Q * maps_.pos[j];
  for (int k = 0; k < 4; ++k)
    if (!p_.workspace.containsBox(P.col(k), Vec3::Zero())) return false;
  return true;
}

bool Octopus::separableFromAll(int j, const Vec3* q4, bool rest) {
  if (j < M_ && !insideWorkspace(j, q4)) return ++rej_[Rejection::kWorkspace], false;
  if (j < M_ && !withinLimits(j, q4)) return false;
  if (j >= nh_all_) return true;
  const Mat34 V = intervalPoints(maps_, j, q4);
  const int count = static_cast<int>(p_.hulls[j].size());
  for (int t = 0; t < count; ++t) {
    const int i = t == 0 ? last_failed_[j] : (t <= last_failed_[j] ? t - 1 : t);
    if (has_plane_[j][i] && planeKeepsBelow(last_plane_[j][i], V)) continue;
    if (axisSeparates(bounds_[j][i], *p_.hulls[j][i], V)) continue;
    Plane pl;
    if (!lp_->separate(*p_.hulls[j][i], V, &pl)) {
      last_failed_[j] = i;
      return ++rej_[sepRejection(j, static_cast<size_t>(i), rest)], false;
    }
    last_plane_[j][i] = pl;
    has_plane_[j][i] = 1;
  }
  return true;
}

SearchResult Octopus::run(double budget_s) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(std::max(0.0, budget_s)));
  const long solves0 = lp_->numSolves();
  while (!open_.empty()) {
    if (Clock::now() > deadline) {
      res_.timed_out = true;
      break;
    }
    const int idx = open_.top().second;
    open_.pop();
    const Node node = nodes_[idx];  // copy: `nodes_` may grow below
    ++res_.nodes_expanded;
    const Visit v = visit(idx, node);
    if (v == Visit::kStop) break;
    if (v == Visit::kExpand) expand(idx, node);
  }
  if (res_.timed_out) ++rej_[Rejection::kTimedOut];
  else if (open_.empty()) ++rej_[Rejection::kExhausted];
  res_.nodes_stored = static_cast<long>(nodes_.size());
  res_.lp_solves = lp_->numSolves() - solves0;
  finish();
  return std::move(res_);
}

Octopus::Visit Octopus::visit(int idx, const Node& node) {
  const int l = node.level;
  if (l < 3) return Visit::kExpand;
  if ((node.q - p_.center).norm() > p_.radius) {  // condition 4
    ++rej_[Rejection::kNodeSphere];
    return Visit::kSkip;
  }
  Vec3 q4[4];
  lastFour(idx, q4);
  if (!separableFromAll(l - 3, q4)) return Visit::kSkip;  // condition 1
  if (l == n_ - 2) {                                     // conditions 2 and 3
    const Vec3 a[4] = {q4[1], q4[2], node.q, node.q};
    const Vec3 b[4] = {q4[2], node.q, node.q, node.q};
    const Vec3 rest[4] = {node.q, node.q, node.q, node.q};
    if (!p_.rest_workspace.containsBox(node.q, Vec3::Zero())) {  // the rest point
      ++rej_[Rejection::kWorkspace];
      return Visit::kSkip;
    }
    if (!separableFromAll(n_ - 4, a, true) || !separableFromAll(n_ - 3, b, true) ||
        !separableFromAll(M_, rest, true)) {
      return Visit::kSkip;
    }
  }
  res_.found_any = true;
  const double dist = (node.q - p_.goal).norm();
  if (dist < best_any_dist_) {
    best_any_dist_ = dist;
    best_any_ = idx;
  }
  if (l != n_ - 2) return Visit::kExpand;
  if (dist < best_complete_dist_) {
    best_complete_dist_ = dist;
    best_complete_ = idx;
  }
  if (dist < o_.goal_tolerance) {
    res_.reached_goal = true;
    return Visit::kStop;
  }
  if (o_.stop_at_first_complete && dist <= (1.0 - o_.min_progress) * start_dist_) return Visit::kStop;
  ++rej_[Rejection::kLittleProgress];
  return Visit::kSkip;
}

// |v_l| <= v_max, |a_{l-1}| <= a_max, and when q_{l+1} is the last free point, |a_{n-3}| <=
// a_max with v_{n-2} = 0.
bool Octopus::sampleBox(const Node& node, Vec3* lo, Vec3* hi) const {
  const int l = node.level;
  bool empty = false;
  for (int k = 0; k < 3; ++k) {
    const double dv = a_lim_[k] * maps_.accelerationStep(l - 1);
    (*lo)[k] = std::max(-v_lim_[k], node.v_prev[k] - dv);
    (*hi)[k] = std::min(v_lim_[k], node.v_prev[k] + dv);
    if (l + 1 == n_ - 2) {
      const double vend = a_lim_[k] * maps_.accelerationStep(n_ - 3);
      (*lo)[k] = std::max((*lo)[k], -vend);
      (*hi)[k] = std::min((*hi)[k], vend);
    }
    if ((*lo)[k] > (*hi)[k]) empty = true;
  }
  return !empty;
}

void Octopus::expand(int idx, const Node& node) {
  const int l = node.level;
  Vec3 lo, hi;
  if (!sampleBox(node, &lo, &hi)) {  // condition 6
    ++rej_[Rejection::kAccelEmpty];
    return;
  }
  const double step = maps_.velocityStep(l);
  // A goal-directed sample besides the grid: the velocity that reaches g in the remaining
  // levels at constant velocity (exactly g at the last level), clipped to the feasible box.
  {
    const int remaining = (n_ - 2) - l;
    const Vec3 v_goal = ((p_.goal - node.q) / (step * remaining)).cwiseMax(lo).cwiseMin(hi);
    const Vec3 q = node.q + step * v_goal;
    if ((q - p_.center).norm() > p_.radius) {
      ++rej_[Rejection::kSampleSphere];
    } else if (static_cast<int>(nodes_.size()) >= o_.max_nodes) {
      ++rej_[Rejection::kNodeCap];
    } else {
      push(idx, node, q, v_goal);
    }
  }
  for (int ix = 0; ix < o_.samples[0]; ++ix) {
    for (int iy = 0; iy < o_.samples[1]; ++iy) {
      for (int iz = 0; iz < o_.samples[2]; ++iz) {
        const int is[3] = {ix, iy, iz};
        Vec3 v;
        for (int k = 0; k < 3; ++k) {
          v[k] = o_.samples[k] == 1 ? 0.5 * (lo[k] + hi[k])
                                    : lo[k] + (hi[k] - lo[k]) * is[k] / (o_.samples[k] - 1);
        }
        const Vec3 q = node.q + step * v;
        if ((q - p_.center).norm() > p_.radius) {  // condition 4, early
          ++rej_[Rejection::kSampleSphere];
          continue;
        }
        const VoxelKey key{static_cast<long>(std::floor(q.x() / voxel_)),
                           static_cast<long>(std::floor(q.y() / voxel_)),
                           static_cast<long>(std::floor(q.z() / voxel_)), l + 1};
        if (!taken_.insert(key).second) {  // condition 5
          ++rej_[Rejection::kVoxel];
          continue;
        }
        if (static_cast<int>(nodes_.size()) >= o_.max_nodes) {
          ++rej_[Rejection::kNodeCap];
          continue;
        }
        push(idx, node, q, v);
      }
    }
  }
}

void Octopus::finish() {
  const int n = n_;
  int chosen = best_complete_ >= 0 ? best_complete_ : best_any_;
  res_.complete = best_complete_ >= 0;
  if (chosen < 0) chosen = 0;
  // Path from the chosen node back to q_2, padded with its last point.
  for (int cur = chosen; cur >= 0; cur = nodes_[cur].parent) res_.q[nodes_[cur].level] = nodes_[cur].q;
  for (int k = nodes_[chosen].level + 1; k <= n; ++k) res_.q[k] = nodes_[chosen].q;
  res_.distance_to_goal = (res_.q[n] - p_.goal).norm();
  // Planes for the returned path (recomputed: a handful of LPs).
  const int nh = static_cast<int>(p_.hulls.size());
  res_.planes.resize(nh);
  res_.separable.resize(nh);
  for (int j = 0; j < nh; ++j) {
    const Vec3 rest[4] = {res_.q[n], res_.q[n], res_.q[n], res_.q[n]};
    const Points3 V = intervalPoints(maps_, j, j < M_ ? &res_.q[j] : rest);
    res_.planes[j].resize(p_.hulls[j].size());
    res_.separable[j].resize(p_.hulls[j].size());
    for (size_t i = 0; i < p_.hulls[j].size(); ++i) {
      res_.separable[j][i] = lp_->separate(*p_.hulls[j][i], V, &res_.planes[j][i]);
    }
  }
}

}  // namespace

SearchResult octopusSearch(const SearchProblem& p, const SearchOptions& o, double budget_s,
                           SeparatorLP* lp) {
  return Octopus(p, o, lp).run(budget_s);
}

}  // namespace mader
