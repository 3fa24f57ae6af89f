#include "mader_monitor/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <tuple>
#include <unordered_map>
#include <utility>

#include "mader/kinematics.hpp"
#include "mader/parse.hpp"
#include "mader/piecewise.hpp"
#include "mader/polynomial.hpp"
#include "mader/statistics.hpp"

namespace mader::monitor {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Events' ends are refined by bisection to this width (s).
constexpr double kEventTimeTol = 1e-9;
// Margin added to every bounding box used for pruning, relative to 1 + |coordinate| (m), to
// absorb the rounding of the evaluations.
constexpr double kBoxMargin = 1e-9;

struct Interval {
  double a = 0.0;
  double b = 0.0;
};

// The maximal intervals of [t0, t1] where build(piece) is negative (or <= 0 when !strict),
// exact per piece up to the rounding of the roots; contiguous intervals of consecutive pieces
// are merged.
template <typename Build>
std::vector<Interval> negativeSet(const FlownPath& path, double t0, double t1, bool strict,
                                  Build build) {
  std::vector<Interval> out;
  auto inside = [strict](double f) { return strict ? f < 0.0 : f <= 0.0; };
  auto append = [&out](double a, double b) {
    if (!out.empty() && out.back().b >= a) {
      out.back().b = std::max(out.back().b, b);
    } else {
      out.push_back({a, b});
    }
  };
  const auto& pieces = path.pieces();
  for (int i = path.pieceAt(t0); i < static_cast<int>(pieces.size()); ++i) {
    const FlownPath::Piece& pc = pieces[i];
    if (pc.begin > t1 || (pc.begin == t1 && t1 > t0)) break;
    const double sa = std::max(t0, pc.begin), sb = std::min(t1, pc.end);
    const Polynomial f = build(pc);
    const double t_ref = pc.hold ? 0.0 : pc.t_ref, h = pc.hold ? 1.0 : pc.h;
    const double ua = (sa - t_ref) / h, ub = (sb - t_ref) / h;
    if (!(sb > sa)) {  // a single instant (t0 == t1)
      if (inside(f(ua))) append(sa, sa);
      continue;
    }
    std::vector<double> us = {ua};
    signChanges(f, ua, ub, &us);
    us.push_back(ub);
    std::vector<double> ts(us.size());
    ts.front() = sa;
    ts.back() = sb;
    for (size_t j = 1; j + 1 < us.size(); ++j) {
      ts[j] = std::clamp(t_ref + h * us[j], ts[j - 1], sb);
    }
    for (size_t j = 0; j + 1 < us.size(); ++j) {
      if (!(us[j + 1] > us[j])) continue;
      if (inside(f(0.5 * (us[j] + us[j + 1])))) append(ts[j], ts[j + 1]);
    }
  }
  return out;
}

// ---------------------------------------------------------------- arc length

double gaussLegendre5(const FlownPath::Piece& p, double a, double b) {
  static const double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                              0.9061798459386640};
  static const double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                              0.2369268850561891, 0.2369268850561891};
  const double m = 0.5 * (a + b), r = 0.5 * (b - a);
  double s = 0.0;
  for (int i = 0; i < 5; ++i) {
    const double u = m + r * x[i];
    const Vec3 d = 3.0 * p.coeffs.col(0) * u * u + 2.0 * p.coeffs.col(1) * u + p.coeffs.col(2);
    s += w[i] * d.norm();
  }
  return s * r;
}

double adaptiveLength(const FlownPath::Piece& p, double a, double b, double whole, double tol,
                      int depth) {
  const double m = 0.5 * (a + b);
  const double left = gaussLegendre5(p, a, m), right = gaussLegendre5(p, m, b);
  if (depth >= 40 || std::abs(left + right - whole) <= tol) return left + right;
  return adaptiveLength(p, a, m, left, 0.5 * tol, depth + 1) +
         adaptiveLength(p, m, b, right, 0.5 * tol, depth + 1);
}

// ---------------------------------------------------------------- helpers

void updateMin(SafetyMin* m, double ratio, double t, const ObjectRef& a, const ObjectRef& b) {
  if (ratio < m->ratio) {
    m->ratio = ratio;
    m->time = t;
    m->a = a;
    m->b = b;
  }
}

std::string vecError(const char* what, const Vec3& v, bool positive) {
  if (!v.allFinite()) return std::string(what) + " is not finite";
  if (positive && !(v.array() > 0.0).all()) return std::string(what) + " must be > 0";
  if (!positive && (v.array() < 0.0).any()) return std::string(what) + " must be >= 0";
  return {};
}

struct Object {
  ObjectRef ref;
  Vec3 half = Vec3::Zero();
  const FlownPath* path = nullptr;          // agents
  const sim::Model* model = nullptr;        // obstacles
  Vec3 speed_bound = Vec3::Zero();          // obstacles: per-axis bound on |v_k|

  Vec3 position(double t) const { return path != nullptr ? path->position(t) : model->position(t); }
};

// The sample grid: t_j = t_start + (t_end - t_start) j / n, j = 0..n, exactly t_end at j = n.
struct Grid {
  double t0 = 0.0, t1 = 0.0;
  long long n = 0;
  double time(long long j) const {
    if (j >= n) return t1;
    return t0 + (t1 - t0) * (static_cast<double>(j) / static_cast<double>(n));
  }
  // Between samples (0 when there is one).
  double spacing() const { return n > 0 ? (t1 - t0) / static_cast<double>(n) : 0.0; }
};

bool overlaps(const Vec3& pa, const Vec3& pb, const Vec3& sum) {
  return ((pa - pb).cwiseAbs().array() < sum.array()).all();
}

std::string refText(const ObjectRef& r);

// The checks computeMetrics and computeSeries share; fills objects (agents, then dynamic and
// static obstacles) when the inputs are valid. Empty when they are, else what is wrong.
std::string checkInputs(const scenario::Scenario& scenario, const std::vector<FlownPath>& agents,
                        double t_start, double t_end, std::vector<Object>* objects) {
  const int N = static_cast<int>(scenario.agents.size());
  std::vector<Object>& obj = *objects;
  obj.clear();
  if (N == 0) return "the scenario has no agent";
  if (agents.size() != scenario.agents.size()) {
    std::ostringstream os;
    os << agents.size() << " flown paths for " << N << " agents in the scenario";
    return os.str();
  }
  if (!std::isfinite(t_start) || !std::isfinite(t_end)) return "time window is not finite";
  if (t_end < t_start) return "time window ends before it begins";
  if (!std::isfinite(scenario.goal_radius) || !(scenario.goal_radius > 0.0)) {
    return "goal_radius must be finite and > 0";
  }
  for (const scenario::AgentSpec& a : scenario.agents) {
    const std::string who = "agent " + std::to_string(a.id) + ": ";
    if (!a.start.allFinite()) return who + "start is not finite";
    if (!a.goal.allFinite()) return who + "goal is not finite";
    if (std::string e = vecError("half_extent", a.half_extent, false); !e.empty()) {
      return who + e;
    }
    if (std::string e = vecError("v_max", a.v_max, true); !e.empty()) return who + e;
    if (std::string e = vecError("a_max", a.a_max, true); !e.empty()) return who + e;
  }

  // Objects: agents, then dynamic and static obstacles.
  for (int i = 0; i < N; ++i) {
    Object o;
    o.ref = {ObjectKind::kAgent, scenario.agents[i].id};
    o.half = scenario.agents[i].half_extent;
    o.path = &agents[i];
    obj.push_back(o);
  }
  for (int pass = 0; pass < 2; ++pass) {
    const auto& list = pass == 0 ? scenario.dynamic_obstacles : scenario.static_obstacles;
    for (const scenario::ObstacleSpec& s : list) {
      if (std::string e = s.model.validate(); !e.empty()) {
        return "obstacle " + std::to_string(s.id) + ": " + e;
      }
      Object o;
      o.ref = {pass == 0 ? ObjectKind::kDynamicObstacle : ObjectKind::kStaticObstacle, s.id};
      o.half = s.model.half_extent;
      o.model = &s.model;
      o.speed_bound = s.model.velocityBound();
      obj.push_back(o);
    }
  }
  for (int a = 0; a < N; ++a) {
    for (size_t b = a + 1; b < obj.size(); ++b) {
      if (!((obj[a].half + obj[b].half).array() > 0.0).all()) {
        return refText(obj[a].ref) + " and " + refText(obj[b].ref) +
               ": sum of half-extents is 0 on some axis";
      }
    }
  }
  return {};
}

// A result (Report, RunSeries) that is only its error.
template <class Result>
Result failed(std::string e) {
  Result bad;
  bad.error = std::move(e);
  return bad;
}

// The options' and the inputs' checks (checkInputs) of computeMetrics and computeSeries.
template <class Options>
std::string checkAll(const Options& options, const scenario::Scenario& scenario,
                     const std::vector<FlownPath>& agents, double t_start, double t_end,
                     std::vector<Object>* objects) {
  if (std::string e = options.validate(); !e.empty()) return "options: " + e;
  return checkInputs(scenario, agents, t_start, t_end, objects);
}

// ---------------------------------------------------------------- collisions

struct CollisionResult {
  std::vector<CollisionEvent> events;
  std::vector<SafetyMin> agent_min;
  std::vector<int> agent_events;  // events involving each agent
  SafetyMin all, aa, ao;
  SafetyMin aa_euclidean;  // ||d|| / (size_a + size_b), agent pairs
  long long pair_samples = 0;
  long long pairs = 0;
};

// An overlap run of one pair on the grid: samples first..last, deepest sample.
struct Run {
  long long first = 0;
  long long last = 0;
  double min_ratio = kInf;
  double min_ratio_time = kNaN;
};

// The edge of an overlap run of a pair, between the grid times `outside` (no overlap) and
// `inside` (overlap), to kEventTimeTol by bisection.
template <class OverlapAt>
double runEdge(double outside, double inside, OverlapAt&& overlapAt) {
  double& l = outside < inside ? outside : inside;
  double& h = outside < inside ? inside : outside;
  const bool rising = &h == &inside;  // the run starts at the edge
  while (h - l > kEventTimeTol) {
    const double m = 0.5 * (l + h);
    if (!(m > l && m < h)) break;
    if (rising) {
      (overlapAt(m) ? h : l) = m;
    } else {
      (overlapAt(m) ? l : h) = m;
    }
  }
  return inside;
}

// Pairs are (a, b) with a an agent and b > a any object. Cost: O(pairs * windows) for the
// bounds, plus the samples of the pairs that are not pruned; memory O(objects * window).
class CollisionCheck {
 public:
  CollisionCheck(const std::vector<Object>& objects, int num_agents, const Grid& grid,
                 long long samples_per_window)
      : objects_(objects), num_agents_(num_agents),
        num_objects_(static_cast<int>(objects.size())), grid_(grid), K_(samples_per_window) {
    res_.agent_min.assign(num_agents, SafetyMin{});
    res_.agent_events.assign(num_agents, 0);
    for (int a = 0; a < num_agents; ++a) res_.pairs += num_objects_ - 1 - a;
  }

  CollisionResult run() {
    if (res_.pairs == 0) return std::move(res_);
    num_windows_ = grid_.n / K_ + 1;
    pos_.resize(num_objects_);
    // An agent's size for the Euclidean ratio: its largest half-extent.
    size_.resize(num_agents_);
    for (int a = 0; a < num_agents_; ++a) size_[a] = objects_[a].half.maxCoeff();
    upperBounds();
    lo_.resize(num_objects_);
    hi_.resize(num_objects_);
    cache_.assign(num_objects_, std::vector<Vec3>(K_));
    cache_window_.assign(num_objects_, -1);
    for (long long w = 0; w < num_windows_; ++w) checkWindow(w);
    for (const auto& [key, run] : runs_) closeRun(key, run);
    auto order = [](const CollisionEvent& x, const CollisionEvent& y) {
      auto k = [](const CollisionEvent& e) {
        return std::make_tuple(e.start, static_cast<int>(e.a.kind), e.a.id,
                               static_cast<int>(e.b.kind), e.b.id);
      };
      return k(x) < k(y);
    };
    std::sort(res_.events.begin(), res_.events.end(), order);
    return std::move(res_);
  }

 private:
  // Pass 1: upper bounds of the minima, from the first sample of every window.
  void upperBounds() {
    thr_agent_.assign(num_agents_, kInf);
    for (long long w = 0; w < num_windows_; ++w) {
      const double t = grid_.time(w * K_);
      for (int o = 0; o < num_objects_; ++o) pos_[o] = objects_[o].position(t);
      for (int a = 0; a < num_agents_; ++a) {
        for (int b = a + 1; b < num_objects_; ++b) {
          const Vec3 sum = objects_[a].half + objects_[b].half;
          const double r = (pos_[a] - pos_[b]).cwiseAbs().cwiseQuotient(sum).maxCoeff();
          thr_agent_[a] = std::min(thr_agent_[a], r);
          if (b < num_agents_) {
            thr_aa_ = std::min(thr_aa_, r);
            thr_agent_[b] = std::min(thr_agent_[b], r);
            thr_e_ = std::min(thr_e_, (pos_[a] - pos_[b]).norm() / (size_[a] + size_[b]));
          } else {
            thr_ao_ = std::min(thr_ao_, r);
          }
        }
      }
    }
  }

  // Pass 2, window w: skip a pair when a lower bound on its ratio over the whole window is
  // >= 1 (no overlap) and above every minimum it could lower; check every sample otherwise.
  void checkWindow(long long w) {
    jA_ = w * K_;
    jB_ = std::min(jA_ + K_ - 1, grid_.n);
    ta_ = grid_.time(jA_);
    tb_ = grid_.time(jB_);
    for (int o = 0; o < num_objects_; ++o) boxOf(o);
    for (int a = 0; a < num_agents_; ++a) {
      for (int b = a + 1; b < num_objects_; ++b) {
        if (pruned(a, b)) continue;
        fill(a, w);
        fill(b, w);
        samplePair(a, b);
        res_.pair_samples += jB_ - jA_ + 1;
      }
    }
  }

  // The box that holds object o over the window [ta, tb], with a margin.
  void boxOf(int o) {
    const Object& ob = objects_[o];
    if (ob.path != nullptr) {
      ob.path->boundingBox(ta_, tb_, &lo_[o], &hi_[o]);
    } else {
      const Vec3 c = ob.model->position(0.5 * (ta_ + tb_));
      const Vec3 r = ob.speed_bound * (0.5 * (tb_ - ta_));
      lo_[o] = c - r;
      hi_[o] = c + r;
    }
    const double m =
        kBoxMargin * (1.0 + std::max(lo_[o].cwiseAbs().maxCoeff(), hi_[o].cwiseAbs().maxCoeff()));
    lo_[o].array() -= m;
    hi_[o].array() += m;
  }

  bool pruned(int a, int b) const {
    const bool agent_agent = b < num_agents_;
    const Vec3 sum = objects_[a].half + objects_[b].half;
    const Vec3 sep = (lo_[b] - hi_[a]).cwiseMax(lo_[a] - hi_[b]).cwiseMax(0.0);
    const double lb = sep.cwiseQuotient(sum).maxCoeff();
    double thr = std::max(agent_agent ? thr_aa_ : thr_ao_, thr_agent_[a]);
    if (agent_agent) thr = std::max(thr, thr_agent_[b]);
    // The Euclidean ratio of an agent pair is bounded below by the separation of the boxes.
    const bool euclid_far = !agent_agent || sep.norm() / (size_[a] + size_[b]) > thr_e_;
    return lb >= 1.0 && lb > thr && euclid_far;
  }

  // Object o's positions at the window's samples (once per window).
  void fill(int o, long long w) {
    if (cache_window_[o] == w) return;
    cache_window_[o] = w;
    const Object& ob = objects_[o];
    if (ob.path != nullptr) {
      const auto& pieces = ob.path->pieces();
      int i = ob.path->pieceAt(ta_);
      for (long long j = jA_; j <= jB_; ++j) {
        const double t = grid_.time(j);
        while (i + 1 < static_cast<int>(pieces.size()) && pieces[i + 1].begin <= t) ++i;
        cache_[o][j - jA_] = ob.path->evalPiece(i, t, 0);
      }
    } else {
      for (long long j = jA_; j <= jB_; ++j) cache_[o][j - jA_] = ob.model->position(grid_.time(j));
    }
  }

  // Every sample of the window for the pair: the minima and the overlap runs.
  void samplePair(int a, int b) {
    const bool agent_agent = b < num_agents_;
    const Vec3 sum = objects_[a].half + objects_[b].half;
    const ObjectRef& ra = objects_[a].ref;
    const ObjectRef& rb = objects_[b].ref;
    const long long key = static_cast<long long>(a) * num_objects_ + b;
    for (long long j = jA_; j <= jB_; ++j) {
      const Vec3 d = (cache_[a][j - jA_] - cache_[b][j - jA_]).cwiseAbs();
      const double r = d.cwiseQuotient(sum).maxCoeff();
      const double t = grid_.time(j);
      updateMin(&res_.all, r, t, ra, rb);
      updateMin(agent_agent ? &res_.aa : &res_.ao, r, t, ra, rb);
      updateMin(&res_.agent_min[a], r, t, ra, rb);
      if (agent_agent) {
        updateMin(&res_.agent_min[b], r, t, ra, rb);
        updateMin(&res_.aa_euclidean, d.norm() / (size_[a] + size_[b]), t, ra, rb);
      }
      if (!(d.array() < sum.array()).all()) continue;
      extendRun(key, j, r, t);
    }
  }

  // Sample j (time t, ratio r) of the pair `key` overlaps.
  void extendRun(long long key, long long j, double r, double t) {
    auto [it, fresh] = runs_.try_emplace(key, Run{j, j});
    Run& run = it->second;
    if (!fresh && run.last != j - 1) {  // a new run of the same pair
      closeRun(key, run);
      run = Run{j, j};
    }
    run.last = j;
    if (r < run.min_ratio) {
      run.min_ratio = r;
      run.min_ratio_time = t;
    }
  }

  // The event of a finished run, its start and end refined between the grid's samples.
  void closeRun(long long key, const Run& run) {
    const int a = static_cast<int>(key / num_objects_), b = static_cast<int>(key % num_objects_);
    const Object& A = objects_[a];
    const Object& B = objects_[b];
    const Vec3 sum = A.half + B.half;
    auto overlapAt = [&](double t) { return overlaps(A.position(t), B.position(t), sum); };
    CollisionEvent e;
    e.a = A.ref;
    e.b = B.ref;
    e.start = run.first == 0
                  ? grid_.time(0)
                  : runEdge(grid_.time(run.first - 1), grid_.time(run.first), overlapAt);
    e.end = run.last == grid_.n
                ? grid_.time(grid_.n)
                : runEdge(grid_.time(run.last + 1), grid_.time(run.last), overlapAt);
    e.min_ratio = run.min_ratio;
    e.min_ratio_time = run.min_ratio_time;
    res_.events.push_back(e);
    ++res_.agent_events[a];
    if (b < num_agents_) ++res_.agent_events[b];
  }

  const std::vector<Object>& objects_;
  const int num_agents_, num_objects_;
  const Grid& grid_;
  const long long K_;
  long long num_windows_ = 0;
  CollisionResult res_;
  std::vector<Vec3> pos_;
  std::vector<double> size_;
  double thr_aa_ = kInf, thr_ao_ = kInf, thr_e_ = kInf;
  std::vector<double> thr_agent_;
  std::unordered_map<long long, Run> runs_;  // by a * num_objects + b
  std::vector<Vec3> lo_, hi_;
  std::vector<std::vector<Vec3>> cache_;
  std::vector<long long> cache_window_;
  // The window being checked: samples jA..jB, times ta..tb.
  long long jA_ = 0, jB_ = 0;
  double ta_ = 0.0, tb_ = 0.0;
};

CollisionResult checkCollisions(const std::vector<Object>& objects, int num_agents,
                                const Grid& grid, long long samples_per_window) {
  return CollisionCheck(objects, num_agents, grid, samples_per_window).run();
}

// ---------------------------------------------------------------- per agent

void agentMotion(const FlownPath& path, double t0, double t1, const MetricsOptions& o,
                 AgentMetrics* m) {
  const auto& pieces = path.pieces();
  for (int i = path.pieceAt(t0); i < static_cast<int>(pieces.size()); ++i) {
    const FlownPath::Piece& p = pieces[i];
    if (p.begin > t1) break;
    if (i > 0 && p.begin > t0 && p.begin <= t1) {
      m->max_position_jump =
          std::max(m->max_position_jump,
                   (path.evalPiece(i, p.begin, 0) - path.evalPiece(i - 1, p.begin, 0)).norm());
      m->max_velocity_jump =
          std::max(m->max_velocity_jump,
                   (path.evalPiece(i, p.begin, 1) - path.evalPiece(i - 1, p.begin, 1)).norm());
    }
    if (p.hold) continue;
    const double sa = std::max(t0, p.begin), sb = std::min(t1, p.end);
    if (!(sb >= sa)) continue;
    std::vector<double> ts = {sa, sb};
    const double ua = (sa - p.t_ref) / p.h, ub = (sb - p.t_ref) / p.h;
    for (int k = 0; k < 3; ++k) {  // the vertex of the quadratic v_k, where a_k changes sign
      std::vector<double> us;
      if (ub > ua) signChanges(derivative(derivative(segmentAxis(p.coeffs, k))), ua, ub, &us);
      for (double u : us) {
        const double t = p.t_ref + p.h * u;
        if (t > sa && t < sb) ts.push_back(t);
      }
    }
    for (double t : ts)
      m->max_velocity = m->max_velocity.cwiseMax(path.evalPiece(i, t, 1).cwiseAbs());
    for (int s = 0; s < 2; ++s) {  // acceleration is linear on a piece
      m->max_acceleration = m->max_acceleration.cwiseMax(path.evalPiece(i, ts[s], 2).cwiseAbs());
    }
    if (sb > sa) {
      // Split at the extrema of the squared speed: the speed is then monotone on each part,
      // and a zero of the velocity (a kink of the speed) is at the end of a part.
      Polynomial g;
      for (int k = 0; k < 3; ++k) {
        const Polynomial v = derivative(segmentAxis(p.coeffs, k));
        g = g + v * v;
      }
      std::vector<double> us = {ua};
      signChanges(derivative(g), ua, ub, &us);
      us.push_back(ub);
      for (size_t j = 0; j + 1 < us.size(); ++j) {
        if (!(us[j + 1] > us[j])) continue;
        m->distance += adaptiveLength(p, us[j], us[j + 1], gaussLegendre5(p, us[j], us[j + 1]),
                                      o.distance_tol, 0);
      }
    }
  }
}

void agentArrival(const FlownPath& path, const scenario::AgentSpec& spec, double goal_radius,
                  double t0, double t1, const MetricsOptions& o, AgentMetrics* m) {
  const double eps = o.rest_speed;
  const std::vector<Interval> rest =
      negativeSet(path, t0, t1, true, [&](const FlownPath::Piece& p) {
        // h^2 (||v||^2 - eps^2) = sum_k (dp_k/du)^2 - eps^2 h^2, in u.
        Polynomial f;
        for (int k = 0; k < 3; ++k) {
          const Polynomial v = derivative(segmentAxis(p.coeffs, k));
          f = f + v * v;
        }
        const double h = p.hold ? 1.0 : p.h;
        f.c[0] -= eps * eps * h * h;
        return f;
      });
  const std::vector<Interval> goal =
      negativeSet(path, t0, t1, false, [&](const FlownPath::Piece& p) {
        Polynomial f;
        for (int k = 0; k < 3; ++k) {
          Polynomial x = segmentAxis(p.coeffs, k);
          x.c[0] -= spec.goal[k];
          f = f + x * x;
        }
        f.c[0] -= goal_radius * goal_radius;
        return f;
      });
  m->reached = !rest.empty() && rest.back().b == t1 && !goal.empty() && goal.back().b == t1;
  if (m->reached) {
    m->arrival_time = std::max(rest.back().a, goal.back().a);
    m->completion_time = m->arrival_time - t0;
  }
  if (rest.empty() || rest.front().a > t0) {
    m->departure_time = t0;
  } else if (rest.front().b < t1) {
    m->departure_time = rest.front().b;
  }
  if (m->reached && m->arrival_time > m->departure_time) {
    m->mean_velocity = (path.position(m->arrival_time) - path.position(m->departure_time)) /
                       (m->arrival_time - m->departure_time);
  }
  for (size_t i = 0; i < rest.size(); ++i) {
    if (i == 0 && rest[i].a == t0) continue;           // the rest at the start
    if (m->reached && i + 1 == rest.size()) continue;  // the rest of the arrival
    ++m->stops;
    m->stop_times.push_back(rest[i].a);
  }
}

// ---------------------------------------------------------------- json helpers

nlohmann::json num(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

nlohmann::json vec(const Vec3& v) {
  return nlohmann::json::array({num(v.x()), num(v.y()), num(v.z())});
}

nlohmann::json ref(const ObjectRef& r) { return {{"kind", toString(r.kind)}, {"id", r.id}}; }

nlohmann::json toJson(const SafetyMin& m) {
  if (!std::isfinite(m.ratio)) return {{"ratio", nullptr}};
  return {{"ratio", m.ratio}, {"time", num(m.time)}, {"a", ref(m.a)}, {"b", ref(m.b)}};
}

nlohmann::json toJson(const TimeSummary& s) {
  return {{"count", s.count},
          {"median", num(s.median)},
          {"p95", num(s.p95)},
          {"max", num(s.max)},
          {"mean", num(s.mean)}};
}

std::string fmt(const char* f, double x) {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

std::string refText(const ObjectRef& r) {
  switch (r.kind) {
    case ObjectKind::kAgent:
      return "agent " + std::to_string(r.id);
    case ObjectKind::kDynamicObstacle:
      return "obstacle " + std::to_string(r.id);
    case ObjectKind::kStaticObstacle:
      return "static " + std::to_string(r.id);
  }
  return "?";
}

}  // namespace

const char* toString(ObjectKind k) {
  switch (k) {
    case ObjectKind::kAgent:
      return "agent";
    case ObjectKind::kDynamicObstacle:
      return "dynamic_obstacle";
    case ObjectKind::kStaticObstacle:
      return "static_obstacle";
  }
  return "unknown";
}

std::string parseLifeEvent(const std::string& text, LifeEvent* out) {
  const size_t at = text.find('@');
  const std::string bad = "'" + text + "': expected ID@T (ID an agent id, T in simulation seconds)";
  if (at == std::string::npos || at == 0 || at + 1 == text.size()) return bad;
  const std::string id = text.substr(0, at), t = text.substr(at + 1);
  if (id.size() > 9 || id.find_first_not_of("0123456789") != std::string::npos) return bad;
  // T: digits, optionally a point and more digits (no sign, no exponent).
  const size_t dot = t.find('.');
  const std::string whole = t.substr(0, dot);
  const std::string frac = dot == std::string::npos ? "1" : t.substr(dot + 1);
  if (whole.empty() || frac.empty() || whole.find_first_not_of("0123456789") != std::string::npos ||
      frac.find_first_not_of("0123456789") != std::string::npos) {
    return bad;
  }
  double v = 0.0;
  if (parseNumber(t, &v) != NumberStatus::kOk) return bad;
  out->agent_id = std::stoi(id);
  out->t = v;
  return {};
}

std::string deadWindows(const std::vector<LifeEvent>& kills, const std::vector<LifeEvent>& restarts,
                        std::vector<DeadWindow>* out) {
  // (t, restart first at equal times is refused below, agent) in time order per agent.
  std::map<int, std::vector<std::pair<double, bool>>> per_agent;  // (t, is_kill)
  for (int pass = 0; pass < 2; ++pass) {
    for (const LifeEvent& e : pass == 0 ? kills : restarts) {
      if (!std::isfinite(e.t) || e.t < 0.0) {
        return std::string(pass == 0 ? "kill" : "restart") + " of agent " +
               std::to_string(e.agent_id) + ": time must be finite and >= 0";
      }
      per_agent[e.agent_id].push_back({e.t, pass == 0});
    }
  }
  std::vector<DeadWindow> windows;
  for (auto& [id, evs] : per_agent) {
    std::stable_sort(evs.begin(), evs.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    const std::string who = "agent " + std::to_string(id);
    for (size_t i = 0; i + 1 < evs.size(); ++i) {
      if (evs[i].first == evs[i + 1].first && evs[i].second != evs[i + 1].second) {
        return who + ": killed and restarted at the same time " + fmt("%g", evs[i].first);
      }
    }
    bool dead = false;
    for (const auto& [t, is_kill] : evs) {
      if (is_kill) {
        if (dead) return who + ": killed at " + fmt("%g", t) + " while dead";
        windows.push_back({id, t, std::numeric_limits<double>::infinity()});
        dead = true;
      } else {
        if (!dead) return who + ": restarted at " + fmt("%g", t) + " while alive";
        windows.back().end = t;
        dead = false;
      }
    }
  }
  std::stable_sort(windows.begin(), windows.end(),
                   [](const DeadWindow& a, const DeadWindow& b) { return a.start < b.start; });
  *out = std::move(windows);
  return {};
}

bool involvesDeadAgent(const CollisionEvent& e, const std::vector<DeadWindow>& dead) {
  for (const DeadWindow& w : dead) {
    const bool of_pair = (e.a.kind == ObjectKind::kAgent && e.a.id == w.agent_id) ||
                         (e.b.kind == ObjectKind::kAgent && e.b.id == w.agent_id);
    if (of_pair && e.start < w.end && e.end >= w.start) return true;
  }
  return false;
}

std::string MetricsOptions::validate() const {
  if (!std::isfinite(step) || !(step > 0.0)) return "step must be finite and > 0";
  if (!std::isfinite(window) || !(window > 0.0)) return "window must be finite and > 0";
  if (!std::isfinite(rest_speed) || !(rest_speed > 0.0)) return "rest_speed must be finite and > 0";
  if (!std::isfinite(distance_tol) || !(distance_tol > 0.0)) {
    return "distance_tol must be finite and > 0";
  }
  if (max_events < 0) return "max_events must be >= 0";
  if (max_samples <= 0) return "max_samples must be > 0";
  for (const DeadWindow& w : dead) {
    if (!std::isfinite(w.start) || std::isnan(w.end) || !(w.end >= w.start)) {
      return "dead window of agent " + std::to_string(w.agent_id) +
             ": start must be finite and end >= start";
    }
  }
  return {};
}

ComputeShare computeShare(const std::vector<IterationStats>& iterations) {
  ComputeShare c;
  std::vector<double> wall, cpu, share, budget;
  double cpu_sum = 0.0, wall_sum = 0.0;
  for (const IterationStats& s : iterations) {
    ++c.iterations;
    wall.push_back(s.total_ms);
    cpu.push_back(s.cpu_ms);
    budget.push_back(s.budget_ms);
    if (std::isfinite(s.cpu_ms) && std::isfinite(s.total_ms) && s.total_ms > 0.0) {
      share.push_back(s.cpu_ms / s.total_ms);
      cpu_sum += s.cpu_ms;
      wall_sum += s.total_ms;
    }
    c.over_budget += s.outcome == "over_budget" ? 1 : 0;
    c.deadline += s.outcome == "deadline" ? 1 : 0;
  }
  c.wall_ms = summarize(wall);
  c.cpu_ms = summarize(cpu);
  c.budget_ms = summarize(budget);
  c.share_count = static_cast<int>(share.size());
  c.share_median = quantile(share, 0.5);
  c.share_p5 = quantile(share, 0.05);
  if (wall_sum > 0.0) c.share_total = cpu_sum / wall_sum;
  if (c.iterations > 0) {
    c.over_budget_fraction = static_cast<double>(c.over_budget) / c.iterations;
    c.deadline_fraction = static_cast<double>(c.deadline) / c.iterations;
  }
  return c;
}

Starvation judgeStarvation(const ComputeShare& c) {
  Starvation s;
  if (c.iterations == 0) {
    s.reason = "no iterations";
    return s;
  }
  std::ostringstream os;
  const double late = c.over_budget_fraction + c.deadline_fraction;
  const bool low_share = c.share_count > 0 && c.share_median < kStarvedShare;
  const bool many_late = late > kStarvedLateFraction;
  s.starved = low_share || many_late;
  if (c.share_count == 0) {
    os << "no CPU figures";
  } else {
    os << "median CPU share " << fmt("%.2f", c.share_median) << (low_share ? " < " : " >= ")
       << fmt("%.2f", kStarvedShare);
  }
  os << "; " << fmt("%.1f", 100.0 * late) << "% of iterations over budget or at the deadline "
     << (many_late ? "> " : "<= ") << fmt("%.0f", 100.0 * kStarvedLateFraction) << "%";
  s.reason = os.str();
  return s;
}

ComputeStats computeStats(const std::vector<IterationStats>& iterations) {
  ComputeStats c;
  std::vector<double> search, opt, check, total;
  std::map<int, std::vector<IterationStats>> by_agent;
  for (const IterationStats& s : iterations) {
    by_agent[s.agent_id].push_back(s);
    ++c.iterations;
    const bool committed = s.outcome == "committed";
    c.committed += committed ? 1 : 0;
    ++c.outcomes[s.outcome];
    AgentCompute& a = c.per_agent[s.agent_id];
    ++a.iterations;
    a.committed += committed ? 1 : 0;
    search.push_back(s.search_ms);
    opt.push_back(s.opt_ms);
    check.push_back(s.check_ms);
    total.push_back(s.total_ms);
  }
  if (c.iterations > 0) c.commit_rate = static_cast<double>(c.committed) / c.iterations;
  c.search_ms = summarize(search);
  c.opt_ms = summarize(opt);
  c.check_ms = summarize(check);
  c.total_ms = summarize(total);
  for (const auto& [id, its] : by_agent) c.per_agent[id].share = computeShare(its);
  c.share = computeShare(iterations);
  c.starvation = judgeStarvation(c.share);
  return c;
}

namespace {

// The sample grid of [t_start, t_end] for `step`; empty when it has at most max_samples
// samples, else what is wrong (`what` needs them: "the check", "the series").
std::string makeGrid(double t_start, double t_end, double step, long long max_samples,
                     const char* what, Grid* grid) {
  grid->t0 = t_start;
  grid->t1 = t_end;
  const double intervals = std::ceil((t_end - t_start) / step);
  if (!(intervals + 1.0 <= static_cast<double>(max_samples))) {
    std::ostringstream os;
    os << what << " needs more than " << max_samples << " samples; use a larger step";
    return os.str();
  }
  grid->n = static_cast<long long>(intervals);
  return {};
}

// The collision check's results in the report (the events marked and counted, then cut to
// options.max_events).
void reportCollisions(CollisionResult* col, const MetricsOptions& options, Report* r) {
  r->pairs = col->pairs;
  r->pair_samples_checked = col->pair_samples;
  r->safety = col->all;
  r->safety_agent_agent = col->aa;
  r->safety_agent_obstacle = col->ao;
  r->safety_agent_agent_euclidean = col->aa_euclidean;
  r->collision_events = static_cast<int>(col->events.size());
  r->dead = options.dead;
  for (CollisionEvent& e : col->events) {
    e.dead_agent = involvesDeadAgent(e, options.dead);
    r->dead_agent_events += e.dead_agent ? 1 : 0;
    if (e.b.kind == ObjectKind::kAgent) {
      ++r->agent_agent_events;
    } else {
      ++r->agent_obstacle_events;
    }
  }
  col->events.resize(std::min(col->events.size(), static_cast<size_t>(options.max_events)));
  r->events = std::move(col->events);
}

// One agent against the workspace on the grid of the collision check.
struct WorkspaceCheck {
  int violations = 0;
  double min_z = kNaN, max_z = kNaN;  // over the samples
};

// Agent i at every sample of the grid: its runs outside the workspace go to r->workspace_events.
WorkspaceCheck checkWorkspace(const scenario::Scenario& scenario, int i, const FlownPath& path,
                              const Grid& grid, double spacing, Report* r) {
  WorkspaceCheck out;
  const Vec3 half = scenario.agents[i].half_extent;
  WorkspaceViolation cur;
  bool in_run = false;
  for (long long k = 0; k <= grid.n; ++k) {
    const double t = k == grid.n ? grid.t1 : grid.t0 + spacing * static_cast<double>(k);
    const Vec3 p = path.position(t);
    if (k == 0 || p.z() < out.min_z) out.min_z = p.z();
    if (k == 0 || p.z() > out.max_z) out.max_z = p.z();
    int face = -1;
    const double depth = scenario.workspace.depthOutside(p, half, &face);
    if (depth > 0.0) {
      if (!in_run) {
        cur = WorkspaceViolation{};
        cur.agent_id = scenario.agents[i].id;
        cur.start = t;
        cur.depth = -1.0;
        in_run = true;
      }
      cur.end = t;
      if (depth > cur.depth) {
        cur.depth = depth;
        cur.depth_time = t;
        cur.face = face;
      }
    }
    if (in_run && (depth <= 0.0 || k == grid.n)) {
      ++out.violations;
      ++r->workspace_violations;
      r->workspace_events.push_back(cur);
      in_run = false;
    }
  }
  return out;
}

// Every agent against the workspace; the events by start, cut to options.max_events.
std::vector<WorkspaceCheck> checkWorkspace(const scenario::Scenario& scenario,
                                           const std::vector<FlownPath>& agents, const Grid& grid,
                                           double spacing, const MetricsOptions& options,
                                           Report* r) {
  std::vector<WorkspaceCheck> out;
  for (size_t i = 0; i < agents.size(); ++i) {
    out.push_back(checkWorkspace(scenario, static_cast<int>(i), agents[i], grid, spacing, r));
  }
  std::stable_sort(r->workspace_events.begin(), r->workspace_events.end(),
                   [](const WorkspaceViolation& a, const WorkspaceViolation& b) {
                     return a.start < b.start;
                   });
  r->workspace_events.resize(
      std::min(r->workspace_events.size(), static_cast<size_t>(options.max_events)));
  return out;
}

// Agent i's motion, arrival and bounds (the collision and workspace figures are added by the
// caller).
AgentMetrics agentMetrics(const scenario::Scenario& scenario, int i, const FlownPath& path,
                          double t_start, double t_end, const MetricsOptions& options) {
  const scenario::AgentSpec& spec = scenario.agents[i];
  AgentMetrics m;
  m.id = spec.id;
  m.messages = static_cast<int>(path.messages().size());
  agentMotion(path, t_start, t_end, options, &m);
  agentArrival(path, spec, scenario.goal_radius, t_start, t_end, options, &m);
  m.velocity_ratio = m.max_velocity.cwiseQuotient(spec.v_max).maxCoeff();
  m.acceleration_ratio = m.max_acceleration.cwiseQuotient(spec.a_max).maxCoeff();
  for (int k = 0; k < 3; ++k) {
    m.lower_bound_time =
        std::max(m.lower_bound_time,
                 minimumTime1D(spec.start[k], 0.0, spec.goal[k], spec.v_max[k], spec.a_max[k]));
  }
  if (m.reached && m.lower_bound_time > 0.0) {
    m.time_efficiency = m.completion_time / m.lower_bound_time;
  }
  return m;
}

// The swarm's figures, from the agents'.
SwarmMetrics swarmMetrics(const std::vector<AgentMetrics>& agents, double t_start) {
  SwarmMetrics s;
  s.all_reached = true;
  double completion = 0.0;
  int free_agents = 0;
  for (const AgentMetrics& m : agents) {
    s.all_reached = s.all_reached && m.reached;
    if (m.reached) completion = std::max(completion, m.completion_time);
    s.total_distance += m.distance;
    s.total_stops += m.stops;
    s.lower_bound_time = std::max(s.lower_bound_time, m.lower_bound_time);
    if (std::isfinite(m.departure_time)) {
      const double d = m.departure_time - t_start;
      if (!(d >= s.first_departure)) s.first_departure = d;  // also when NaN
      if (!(d <= s.last_departure)) s.last_departure = d;
    }
    if (m.reached && !(m.completion_time >= s.first_arrival)) s.first_arrival = m.completion_time;
    free_agents += m.collision_events == 0 ? 1 : 0;
  }
  if (s.all_reached) {
    s.completion_time = completion;
    if (s.lower_bound_time > 0.0) s.time_efficiency = completion / s.lower_bound_time;
  }
  s.collision_free_percent = 100.0 * free_agents / static_cast<int>(agents.size());
  return s;
}

}  // namespace

Report computeMetrics(const scenario::Scenario& scenario, const std::vector<FlownPath>& agents,
                      double t_start, double t_end, const MetricsOptions& options,
                      const std::vector<IterationStats>& iterations) {
  auto fail = [](std::string e) { return failed<Report>(std::move(e)); };
  std::vector<Object> objects;
  if (std::string e = checkAll(options, scenario, agents, t_start, t_end, &objects); !e.empty()) {
    return fail(e);
  }
  const int N = static_cast<int>(scenario.agents.size());
  Grid grid;
  if (std::string e = makeGrid(t_start, t_end, options.step, options.max_samples, "the check", &grid);
      !e.empty()) {
    return fail(e);
  }
  const double spacing = grid.spacing();
  const long long K =
      spacing > 0.0 ? std::max(1LL, static_cast<long long>(options.window / spacing)) : 1;
  Report r;
  r.t_start = t_start;
  r.t_end = t_end;
  r.step = spacing;
  r.num_samples = grid.n + 1;

  CollisionResult col = checkCollisions(objects, N, grid, K);
  reportCollisions(&col, options, &r);
  const std::vector<WorkspaceCheck> ws = checkWorkspace(scenario, agents, grid, spacing, options, &r);
  for (int i = 0; i < N; ++i) {
    AgentMetrics m = agentMetrics(scenario, i, agents[i], t_start, t_end, options);
    m.collision_events = col.agent_events[i];
    m.safety = col.agent_min[i];
    m.workspace_violations = ws[i].violations;
    m.min_z = ws[i].min_z;
    m.max_z = ws[i].max_z;
    r.agents.push_back(std::move(m));
  }
  r.swarm = swarmMetrics(r.agents, t_start);
  r.compute = computeStats(iterations);
  return r;
}

nlohmann::json toJson(const ComputeShare& c) {
  return {{"iterations", c.iterations},
          {"wall_ms", toJson(c.wall_ms)},
          {"cpu_ms", toJson(c.cpu_ms)},
          {"share_count", c.share_count},
          {"share_median", num(c.share_median)},
          {"share_p5", num(c.share_p5)},
          {"share_total", num(c.share_total)},
          {"budget_ms", toJson(c.budget_ms)},
          {"over_budget", c.over_budget},
          {"deadline", c.deadline},
          {"over_budget_fraction", num(c.over_budget_fraction)},
          {"deadline_fraction", num(c.deadline_fraction)}};
}

nlohmann::json toJson(const ComputeStats& c) {
  nlohmann::json outcomes = nlohmann::json::object();
  for (const auto& [name, count] : c.outcomes) outcomes[name] = count;
  nlohmann::json per_agent = nlohmann::json::array();
  for (const auto& [id, a] : c.per_agent) {
    per_agent.push_back(
        {{"id", id},
         {"iterations", a.iterations},
         {"committed", a.committed},
         {"commit_rate", num(a.iterations > 0 ? double(a.committed) / a.iterations : kNaN)},
         {"share", toJson(a.share)}});
  }
  return {{"iterations", c.iterations},
          {"committed", c.committed},
          {"commit_rate", num(c.commit_rate)},
          {"search_ms", toJson(c.search_ms)},
          {"opt_ms", toJson(c.opt_ms)},
          {"check_ms", toJson(c.check_ms)},
          {"total_ms", toJson(c.total_ms)},
          {"outcomes", outcomes},
          {"per_agent", per_agent},
          {"share", toJson(c.share)}};
}

namespace {

nlohmann::json swarmJson(const SwarmMetrics& s) {
  return {{"all_reached", s.all_reached},
          {"completion_time", num(s.completion_time)},
          {"total_distance", num(s.total_distance)},
          {"total_stops", s.total_stops},
          {"lower_bound_time", num(s.lower_bound_time)},
          {"time_efficiency", num(s.time_efficiency)},
          {"collision_free_percent", num(s.collision_free_percent)},
          {"first_departure", num(s.first_departure)},
          {"last_departure", num(s.last_departure)},
          {"first_arrival", num(s.first_arrival)}};
}

nlohmann::json safetyJson(const Report& r) {
  nlohmann::json events = nlohmann::json::array();
  for (const CollisionEvent& e : r.events) {
    events.push_back({{"a", ref(e.a)},
                      {"b", ref(e.b)},
                      {"start", num(e.start)},
                      {"end", num(e.end)},
                      {"min_ratio", num(e.min_ratio)},
                      {"min_ratio_time", num(e.min_ratio_time)},
                      {"dead_agent", e.dead_agent}});
  }
  nlohmann::json dead = nlohmann::json::array();
  for (const DeadWindow& w : r.dead) {
    dead.push_back({{"agent", w.agent_id}, {"start", num(w.start)}, {"end", num(w.end)}});
  }
  return {{"min", toJson(r.safety)},
          {"agent_agent", toJson(r.safety_agent_agent)},
          {"agent_obstacle", toJson(r.safety_agent_obstacle)},
          {"agent_agent_euclidean", toJson(r.safety_agent_agent_euclidean)},
          {"collision_events", r.collision_events},
          {"agent_agent_events", r.agent_agent_events},
          {"agent_obstacle_events", r.agent_obstacle_events},
          {"dead_agent_events", r.dead_agent_events},
          {"live_events", r.collision_events - r.dead_agent_events},
          {"dead_windows", dead},
          {"events", events},
          {"pairs", r.pairs},
          {"pair_samples_checked", r.pair_samples_checked}};
}

nlohmann::json workspaceReportJson(const Report& r) {
  nlohmann::json ws_events = nlohmann::json::array();
  for (const WorkspaceViolation& e : r.workspace_events) {
    ws_events.push_back({{"agent", e.agent_id},
                         {"start", num(e.start)},
                         {"end", num(e.end)},
                         {"depth", num(e.depth)},
                         {"depth_time", num(e.depth_time)},
                         {"face", workspaceFaceName(e.face)}});
  }
  return {{"violations", r.workspace_violations}, {"events", ws_events}};
}

nlohmann::json agentJson(const AgentMetrics& m) {
  nlohmann::json stops = nlohmann::json::array();
  for (double t : m.stop_times) stops.push_back(num(t));
  return {{"id", m.id},
          {"messages", m.messages},
          {"reached", m.reached},
          {"arrival_time", num(m.arrival_time)},
          {"completion_time", num(m.completion_time)},
          {"distance", num(m.distance)},
          {"stops", m.stops},
          {"stop_times", stops},
          {"departure_time", num(m.departure_time)},
          {"mean_velocity", vec(m.mean_velocity)},
          {"max_velocity", vec(m.max_velocity)},
          {"max_acceleration", vec(m.max_acceleration)},
          {"velocity_ratio", num(m.velocity_ratio)},
          {"acceleration_ratio", num(m.acceleration_ratio)},
          {"max_position_jump", num(m.max_position_jump)},
          {"max_velocity_jump", num(m.max_velocity_jump)},
          {"lower_bound_time", num(m.lower_bound_time)},
          {"time_efficiency", num(m.time_efficiency)},
          {"collision_events", m.collision_events},
          {"workspace_violations", m.workspace_violations},
          {"min_z", num(m.min_z)},
          {"max_z", num(m.max_z)},
          {"safety", toJson(m.safety)}};
}

}  // namespace

nlohmann::json toJson(const Report& r) {
  nlohmann::json j;
  if (!r.ok()) {
    j["error"] = r.error;
    return j;
  }
  j["window"] = {{"t_start", num(r.t_start)},
                 {"t_end", num(r.t_end)},
                 {"step", num(r.step)},
                 {"num_samples", r.num_samples}};
  j["swarm"] = swarmJson(r.swarm);
  j["safety"] = safetyJson(r);
  j["workspace"] = workspaceReportJson(r);
  nlohmann::json agents = nlohmann::json::array();
  for (const AgentMetrics& m : r.agents) agents.push_back(agentJson(m));
  j["agents"] = agents;
  j["compute"] = toJson(r.compute);
  // Top level, for people and scripts: whether the figures of the run are those of starved
  // agents (judgeStarvation).
  j["starved"] = r.compute.starvation.starved;
  j["starved_reason"] = r.compute.starvation.reason;
  return j;
}

namespace {

std::string minText(const SafetyMin& m) {
  if (!std::isfinite(m.ratio)) return std::string("-");
  return fmt("%.3f", m.ratio) + " at t = " + fmt("%.3f", m.time) + " s (" + refText(m.a) + ", " +
         refText(m.b) + ")";
}

// The window, swarm and safety lines of the table.
void tableSummary(const Report& r, std::ostream& os) {
  char line[256];
  std::snprintf(line, sizeof line, "window   t = [%.3f, %.3f] s, %lld samples every %.3f ms\n",
                r.t_start, r.t_end, r.num_samples, r.step * 1e3);
  os << line;
  const SwarmMetrics& s = r.swarm;
  int reached = 0;
  for (const AgentMetrics& m : r.agents) reached += m.reached ? 1 : 0;
  os << "swarm    reached " << reached << "/" << r.agents.size() << ", completion "
     << fmt("%.3f", s.completion_time) << " s (lower bound " << fmt("%.3f", s.lower_bound_time)
     << " s, efficiency " << fmt("%.3f", s.time_efficiency) << "), distance "
     << fmt("%.2f", s.total_distance) << " m, stops " << s.total_stops << "\n";
  os << "safety   min ratio " << minText(r.safety) << "\n";
  os << "         agent-agent " << minText(r.safety_agent_agent) << "\n";
  os << "         agent-obstacle " << minText(r.safety_agent_obstacle) << "\n";
  os << "         collisions " << r.collision_events << " (agent-agent " << r.agent_agent_events
     << ", agent-obstacle " << r.agent_obstacle_events << ", with a dead agent "
     << r.dead_agent_events << "), collision-free agents "
     << fmt("%.1f", s.collision_free_percent) << "%\n";
  os << "         workspace violations " << r.workspace_violations << "\n";
}

// The first ten workspace violations and collision events.
void tableEvents(const Report& r, std::ostream& os) {
  for (size_t i = 0; i < std::min<size_t>(r.workspace_events.size(), 10); ++i) {
    const WorkspaceViolation& e = r.workspace_events[i];
    os << "           agent " << e.agent_id << " " << fmt("%.3f", e.start) << "-"
       << fmt("%.3f", e.end) << " s, " << fmt("%.3f", e.depth) << " m past "
       << workspaceFaceName(e.face) << " at t = " << fmt("%.3f", e.depth_time) << " s\n";
  }
  const size_t shown = std::min<size_t>(r.events.size(), 10);
  for (size_t i = 0; i < shown; ++i) {
    const CollisionEvent& e = r.events[i];
    os << "         " << refText(e.a) << " x " << refText(e.b) << ": [" << fmt("%.4f", e.start)
       << ", " << fmt("%.4f", e.end) << "] s, min ratio " << fmt("%.3f", e.min_ratio)
       << (e.dead_agent ? " (a dead agent)" : "") << "\n";
  }
  if (r.collision_events > static_cast<int>(shown)) {
    os << "         ... " << (r.collision_events - static_cast<int>(shown)) << " more\n";
  }
}

// One row per agent.
void tableAgents(const Report& r, std::ostream& os) {
  char line[256];
  std::snprintf(line, sizeof line, "%6s %7s %10s %9s %7s %9s %5s %6s %6s %9s %6s %5s\n", "agent",
                "reached", "complete_s", "bound_s", "effic", "dist_m", "stops", "v/vmax", "a/amax",
                "min_ratio", "events", "msgs");
  os << line;
  for (const AgentMetrics& m : r.agents) {
    std::snprintf(line, sizeof line, "%6d %7s %10s %9s %7s %9s %5d %6s %6s %9s %6d %5d\n", m.id,
                  m.reached ? "yes" : "no", fmt("%.3f", m.completion_time).c_str(),
                  fmt("%.3f", m.lower_bound_time).c_str(), fmt("%.3f", m.time_efficiency).c_str(),
                  fmt("%.2f", m.distance).c_str(), m.stops, fmt("%.3f", m.velocity_ratio).c_str(),
                  fmt("%.3f", m.acceleration_ratio).c_str(), fmt("%.3f", m.safety.ratio).c_str(),
                  m.collision_events, m.messages);
    os << line;
  }
}

// The stage times and the outcomes of the iterations.
void tableStages(const ComputeStats& c, std::ostream& os) {
  char line[256];
  std::snprintf(line, sizeof line, "%9s %7s %10s %10s %10s\n", "ms", "count", "median", "p95",
                "max");
  os << line;
  for (const auto& [name, t] : {std::pair<const char*, const TimeSummary&>{"search", c.search_ms},
                                {"opt", c.opt_ms},
                                {"check", c.check_ms},
                                {"total", c.total_ms}}) {
    std::snprintf(line, sizeof line, "%9s %7d %10s %10s %10s\n", name, t.count,
                  fmt("%.3f", t.median).c_str(), fmt("%.3f", t.p95).c_str(),
                  fmt("%.3f", t.max).c_str());
    os << line;
  }
  os << "outcomes";
  for (const auto& [name, count] : c.outcomes) os << " " << (name.empty() ? "?" : name) << "=" << count;
  os << "\n";
}

// The compute share: wall and CPU time of the iterations, how much of a core they got, their
// wall budget and how many ran out of it; per agent, then all.
void tableShare(const ComputeStats& c, std::ostream& os) {
  char line[256];
  std::snprintf(line, sizeof line, "%6s %6s %8s %8s %8s %8s %6s %6s %6s %9s %7s %7s\n", "share",
                "iters", "wall_med", "wall_p95", "cpu_med", "cpu_p95", "share", "sh_p5", "sh_tot",
                "budget_ms", "overb%", "dline%");
  os << line;
  auto row = [&](const std::string& who, const ComputeShare& a) {
    std::snprintf(line, sizeof line, "%6s %6d %8s %8s %8s %8s %6s %6s %6s %9s %7s %7s\n",
                  who.c_str(), a.iterations, fmt("%.1f", a.wall_ms.median).c_str(),
                  fmt("%.1f", a.wall_ms.p95).c_str(), fmt("%.1f", a.cpu_ms.median).c_str(),
                  fmt("%.1f", a.cpu_ms.p95).c_str(), fmt("%.2f", a.share_median).c_str(),
                  fmt("%.2f", a.share_p5).c_str(), fmt("%.2f", a.share_total).c_str(),
                  fmt("%.0f", a.budget_ms.median).c_str(),
                  fmt("%.1f", 100.0 * a.over_budget_fraction).c_str(),
                  fmt("%.1f", 100.0 * a.deadline_fraction).c_str());
    os << line;
  };
  for (const auto& [id, a] : c.per_agent) row(std::to_string(id), a.share);
  row("all", c.share);
}

}  // namespace

std::string toTable(const Report& r) {
  if (!r.ok()) return "error: " + r.error + "\n";
  std::ostringstream os;
  tableSummary(r, os);
  tableEvents(r, os);
  tableAgents(r, os);
  const ComputeStats& c = r.compute;
  os << "compute  " << c.iterations << " iterations, " << c.committed << " committed (rate "
     << fmt("%.3f", c.commit_rate) << ")\n";
  if (c.iterations > 0) {
    tableStages(c, os);
    tableShare(c, os);
  }
  os << (c.starvation.starved ? "STARVED: the agents were starved of CPU: "
                              : "not starved: ")
     << c.starvation.reason << "\n";
  return os.str();
}

// ---------------------------------------------------------------- series

std::string SeriesOptions::validate() const {
  if (!std::isfinite(step) || !(step > 0.0)) return "step must be finite and > 0";
  if (max_samples <= 0) return "max_samples must be > 0";
  return {};
}

namespace {

// The series of the grid's samples, sized, with what does not change along them.
void seriesOutline(const scenario::Scenario& scenario, const Grid& grid, RunSeries* out) {
  const size_t samples = static_cast<size_t>(grid.n + 1);
  out->t.resize(samples);
  out->agent_agent.assign(samples, kInf);
  out->agent_dynamic.assign(samples, kInf);
  out->agent_static.assign(samples, kInf);
  for (const scenario::AgentSpec& a : scenario.agents) {
    AgentSeries as;
    as.id = a.id;
    as.half_extent = a.half_extent;
    as.v_max = a.v_max;
    as.start = a.start;
    as.goal = a.goal;
    as.p.resize(samples);
    as.v.resize(samples);
    out->agents.push_back(std::move(as));
  }
  for (const scenario::ObstacleSpec& o : scenario.dynamic_obstacles) {
    out->dynamic_obstacles.push_back({o.id, o.model.half_extent, {}});
    out->dynamic_obstacles.back().p.resize(samples);
  }
  for (const scenario::ObstacleSpec& o : scenario.static_obstacles) {
    out->static_obstacles.push_back({o.id, o.model.half_extent, {o.model.position(grid.t0)}});
  }
}

// Sample j: the positions, the agents' velocities, and the smallest ratio of each kind of pair.
void seriesSample(const std::vector<Object>& objects, const std::vector<FlownPath>& agents,
                  const Grid& grid, long long j, std::vector<Vec3>* pos, RunSeries* out) {
  const int N = static_cast<int>(agents.size());
  const int num_objects = static_cast<int>(objects.size());
  const double t = grid.time(j);
  out->t[j] = t;
  for (int o = 0; o < num_objects; ++o) (*pos)[o] = objects[o].position(t);
  for (int a = 0; a < N; ++a) {
    out->agents[a].p[j] = (*pos)[a];
    out->agents[a].v[j] = agents[a].velocity(t);
  }
  for (size_t d = 0; d < out->dynamic_obstacles.size(); ++d) {
    out->dynamic_obstacles[d].p[j] = (*pos)[N + d];
  }
  for (int a = 0; a < N; ++a) {
    for (int b = a + 1; b < num_objects; ++b) {
      const Vec3 sum = objects[a].half + objects[b].half;
      const double r = ((*pos)[a] - (*pos)[b]).cwiseAbs().cwiseQuotient(sum).maxCoeff();
      double* m = nullptr;
      switch (objects[b].ref.kind) {
        case ObjectKind::kAgent:
          m = &out->agent_agent[j];
          break;
        case ObjectKind::kDynamicObstacle:
          m = &out->agent_dynamic[j];
          break;
        case ObjectKind::kStaticObstacle:
          m = &out->agent_static[j];
          break;
      }
      *m = std::min(*m, r);
    }
  }
}

// The iterations per agent, by time; those without a time are only counted.
void seriesIterations(const std::vector<IterationStats>& iterations, RunSeries* out) {
  for (const IterationStats& s : iterations) {
    if (!std::isfinite(s.t)) {
      ++out->iterations_without_time;
      continue;
    }
    out->iterations[s.agent_id].push_back(s);
  }
  for (auto& [id, its] : out->iterations) {
    std::stable_sort(its.begin(), its.end(),
                     [](const IterationStats& x, const IterationStats& y) { return x.t < y.t; });
  }
}

}  // namespace

RunSeries computeSeries(const scenario::Scenario& scenario, const std::vector<FlownPath>& agents,
                        double t_start, double t_end, const SeriesOptions& options,
                        const std::vector<IterationStats>& iterations) {
  auto fail = [](std::string e) { return failed<RunSeries>(std::move(e)); };
  std::vector<Object> objects;
  if (std::string e = checkAll(options, scenario, agents, t_start, t_end, &objects); !e.empty()) {
    return fail(e);
  }
  // The grid of computeMetrics for the same step.
  Grid grid;
  if (std::string e =
          makeGrid(t_start, t_end, options.step, options.max_samples, "the series", &grid);
      !e.empty()) {
    return fail(e);
  }
  RunSeries out;
  out.t_start = t_start;
  out.t_end = t_end;
  out.step = grid.spacing();
  seriesOutline(scenario, grid, &out);
  std::vector<Vec3> pos(objects.size());
  for (long long j = 0; j <= grid.n; ++j) seriesSample(objects, agents, grid, j, &pos, &out);
  seriesIterations(iterations, &out);
  return out;
}

nlohmann::json toJson(const RunSeries& s) {
  nlohmann::json j;
  if (!s.ok()) {
    j["error"] = s.error;
    return j;
  }
  auto list = [](const std::vector<double>& v) {
    nlohmann::json a = nlohmann::json::array();
    for (double x : v) a.push_back(num(x));
    return a;
  };
  // Columns per axis: [[x...], [y...], [z...]] (smaller than a list of triples).
  auto columns = [](const std::vector<Vec3>& v) {
    nlohmann::json c = nlohmann::json::array();
    for (int k = 0; k < 3; ++k) {
      nlohmann::json a = nlohmann::json::array();
      for (const Vec3& x : v) a.push_back(num(x[k]));
      c.push_back(std::move(a));
    }
    return c;
  };
  j["window"] = {{"t_start", num(s.t_start)}, {"t_end", num(s.t_end)}, {"step", num(s.step)}};
  j["t"] = list(s.t);
  j["separation"] = {{"measure", "box ratio max_k |delta_k| / (h_a,k + h_b,k); < 1: overlap"},
                     {"agent_agent", list(s.agent_agent)},
                     {"agent_dynamic", list(s.agent_dynamic)},
                     {"agent_static", list(s.agent_static)}};
  nlohmann::json agents = nlohmann::json::array();
  for (const AgentSeries& a : s.agents) {
    agents.push_back({{"id", a.id},
                      {"half_extent", vec(a.half_extent)},
                      {"v_max", vec(a.v_max)},
                      {"start", vec(a.start)},
                      {"goal", vec(a.goal)},
                      {"p", columns(a.p)},
                      {"v", columns(a.v)}});
  }
  j["agents"] = agents;
  for (int pass = 0; pass < 2; ++pass) {
    nlohmann::json obs = nlohmann::json::array();
    for (const ObstacleSeries& o : pass == 0 ? s.dynamic_obstacles : s.static_obstacles) {
      obs.push_back({{"id", o.id}, {"half_extent", vec(o.half_extent)}, {"p", columns(o.p)}});
    }
    j[pass == 0 ? "dynamic_obstacles" : "static_obstacles"] = obs;
  }
  nlohmann::json compute = nlohmann::json::array();
  for (const auto& [id, its] : s.iterations) {
    std::vector<double> t, total, budget;
    nlohmann::json outcome = nlohmann::json::array();
    for (const IterationStats& it : its) {
      t.push_back(it.t);
      total.push_back(it.total_ms);
      budget.push_back(it.budget_ms);
      outcome.push_back(it.outcome);
    }
    compute.push_back({{"id", id},
                       {"t", list(t)},
                       {"total_ms", list(total)},
                       {"budget_ms", list(budget)},
                       {"outcome", outcome}});
  }
  j["compute"] = compute;
  j["iterations_without_time"] = s.iterations_without_time;
  return j;
}

}  // namespace mader::monitor
