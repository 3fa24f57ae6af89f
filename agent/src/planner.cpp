#include "mader/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "mader/enclosure.hpp"

namespace mader {

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSuccess: return "success";
    case PlanStatus::kInvalidRequest: return "invalid_request";
    case PlanStatus::kSearchFailed: return "search_failed";
    case PlanStatus::kOptimizerInfeasible: return "optimizer_infeasible";
    case PlanStatus::kDeadline: return "deadline";
  }
  return "unknown";
}

namespace {

bool positiveFinite(const Vec3& v) { return v.allFinite() && (v.array() > 0.0).all(); }

std::string validateTrajectory(const OtherTrajectory& o, size_t idx) {
  std::string e = o.trajectory.validate();
  if (e.empty() && (!o.half_extent.allFinite() || (o.half_extent.array() < 0.0).any())) {
    e = "half-extent must be finite and non-negative";
  }
  if (e.empty() && o.trajectory.numSegments() > 100000) e = "too many segments";
  if (!e.empty()) {
    std::ostringstream os;
    os << "others[" << idx << "] (id " << o.id << "): " << e;
    return os.str();
  }
  return {};
}

}  // namespace

std::string PlannerOptions::validate() const {
  if (num_pol < 3 || num_pol > 50) return "num_pol must be in [3, 50]";
  if (!std::isfinite(radius) || radius <= 0.0) return "radius must be positive";
  if (!positiveFinite(v_max)) return "v_max must be positive and finite on every axis";
  if (!positiveFinite(a_max)) return "a_max must be positive and finite on every axis";
  if (!half_extent.allFinite() || (half_extent.array() < 0.0).any()) {
    return "half_extent must be finite and non-negative";
  }
  if (!std::isfinite(gamma) || gamma < 1e-3 || gamma > 10.0) return "gamma must be in [1e-3, 10] s";
  if (!std::isfinite(alloc_factor) || alloc_factor < 1.0) return "alloc_factor must be >= 1";
  if (!std::isfinite(min_duration) || min_duration <= 0.0) return "min_duration must be positive";
  if (!std::isfinite(omega) || omega < 0.0) return "omega must be non-negative";
  if (!std::isfinite(terminal_hold_s) || terminal_hold_s < 0.0 || terminal_hold_s > 60.0) {
    return "terminal_hold_s must be in [0, 60]";
  }
  for (int k = 0; k < 3; ++k) {
    if (search.samples[k] < 1 || search.samples[k] > 50) return "search samples must be in [1, 50]";
  }
  if (!std::isfinite(search.bias) || search.bias < 0.0) return "search bias must be >= 0";
  if (!std::isfinite(search.voxel_fraction) || search.voxel_fraction <= 0.0) {
    return "search voxel_fraction must be positive";
  }
  if (!std::isfinite(search.goal_tolerance) || search.goal_tolerance <= 0.0) {
    return "search goal_tolerance must be positive";
  }
  if (search.max_nodes < 1) return "search max_nodes must be >= 1";
  if (!std::isfinite(search.min_progress) || search.min_progress < 0.0 || search.min_progress > 1.0) {
    return "search min_progress must be in [0, 1]";
  }
  if (!std::isfinite(optimizer.feasibility_tol) || optimizer.feasibility_tol <= 0.0 ||
      optimizer.feasibility_tol >= 0.1) {
    return "optimizer feasibility_tol must be in (0, 0.1)";
  }
  if (!std::isfinite(optimizer.limit_margin) || optimizer.limit_margin < 0.0 ||
      optimizer.limit_margin >= 0.5) {
    return "optimizer limit_margin must be in [0, 0.5)";
  }
  if (optimizer.max_evaluations < 1) return "optimizer max_evaluations must be >= 1";
  if (!std::isfinite(fallback_radius_factor) || fallback_radius_factor < 0.0 ||
      fallback_radius_factor >= 1.0) {
    return "fallback_radius_factor must be in [0, 1)";
  }
  if (!std::isfinite(verify_tol) || verify_tol <= 0.0 || verify_tol >= 0.5) {
    return "verify_tol must be in (0, 0.5)";
  }
  if (!std::isfinite(workspace_margin) || workspace_margin < 0.0 || workspace_margin > 1.0) {
    return "workspace_margin must be in [0, 1] m";
  }
  if (!std::isfinite(workspace_start_tolerance) || workspace_start_tolerance < 0.0 ||
      workspace_start_tolerance > 10.0) {
    return "workspace_start_tolerance must be in [0, 10] m";
  }
  return {};
}

std::string verifyCandidate(const OptimizerProblem& p, const std::vector<Vec3>& q,
                            const std::vector<Plane>& planes, double sep_tol) {
  OptimizerOptions o;
  o.limit_margin = 0.0;  // nominal limits
  const TrajectoryNlp nlp(p, o);
  for (const Vec3& v : q)
    if (!v.allFinite()) return "non-finite control point";
  for (const Plane& pl : planes)
    if (!pl.n.allFinite() || !std::isfinite(pl.d)) return "non-finite plane";
  const std::vector<double> x = nlp.pack(q, planes);
  std::vector<double> c(nlp.numConstraints());
  nlp.constraints(x.data(), c.data(), nullptr);
  // Separation keeps a positive margin; the sphere may be exceeded by a hair (obstacles are
  // only dropped beyond 1% of r); velocity and acceleration limits must hold as stated.
  struct Family {
    const char* name;
    int begin, end;
    double tol;
  } families[] = {{"plane separation", 0, nlp.sepEnd(), sep_tol},
                  {"sphere", nlp.sepEnd(), nlp.sphereEnd(), 1e-2},
                  {"velocity", nlp.sphereEnd(), nlp.velocityEnd(), 1e-12},
                  {"acceleration", nlp.velocityEnd(), nlp.accelerationEnd(), 1e-12},
                  // metres beyond a box that the planner puts workspace_margin inside the
                  // nominal one; within the optimizer's feasibility tolerance (1e-3)
                  {"workspace", nlp.accelerationEnd(), nlp.numConstraints(), 2e-3}};
  for (const Family& f : families) {
    for (int i = f.begin; i < f.end; ++i) {
      if (c[i] > f.tol) {
        std::ostringstream os;
        os << f.name << " constraint violated by " << c[i];
        return os.str();
      }
    }
  }
  const int n = p.num_pol + 2;
  if ((q[0] - p.q0).norm() > 1e-12 || (q[1] - p.q1).norm() > 1e-12 ||
      (q[2] - p.q2).norm() > 1e-12 || (q[n] - q[n - 2]).norm() > 0.0 ||
      (q[n - 1] - q[n - 2]).norm() > 0.0) {
    return "boundary control points altered";
  }
  return {};
}

PlanResult Planner::plan(const PlanRequest& req) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  PlanResult res = planAt(req, options_.radius);
  const double f = options_.fallback_radius_factor;
  const bool retry = res.status == PlanStatus::kSearchFailed ||
                     res.status == PlanStatus::kOptimizerInfeasible ||
                     res.status == PlanStatus::kDeadline;
  if (!retry || !(f > 0.0)) return res;
  // A shorter plan in a smaller sphere: shorter intervals, so tighter enclosures of what moves
  // near the start (an agent at rest with an obstacle coming at it needs this to escape).
  const double spent = std::chrono::duration<double>(Clock::now() - t0).count();
  const double total = req.search_budget_s + req.optimizer_budget_s;
  const double left = total - spent;
  if (left < 0.1 * total) return res;
  PlanRequest r2 = req;
  r2.search_budget_s = left * req.search_budget_s / total;
  r2.optimizer_budget_s = left * req.optimizer_budget_s / total;
  PlanResult res2 = planAt(r2, options_.radius * f);
  res2.fallback_used = true;
  res2.search_ms += res.search_ms;
  res2.opt_ms += res.opt_ms;
  res2.setup_ms += res.setup_ms;
  res2.search.rejections += res.search.rejections;  // both searches' counts
  res2.total_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (res2.status != PlanStatus::kSuccess) {
    res2.message = res.message + "; with radius " + std::to_string(options_.radius * f) + ": " +
                   res2.message;
  }
  return res2;
}

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point a) {
  return std::chrono::duration<double, std::milli>(Clock::now() - a).count();
}

// The first problem of the request's numbers (state, budgets, sizes, guide, others, boxes,
// initial limits), or "".
std::string requestError(const PlanRequest& req) {
  std::string err;
  if (!std::isfinite(req.t_in) || !req.p.allFinite() || !req.v.allFinite() ||
      !req.a.allFinite() || !req.terminal_goal.allFinite()) {
    err = "initial state, start time and goal must be finite";
  } else if (!(req.search_budget_s > 0.0) || !(req.optimizer_budget_s > 0.0) ||
             !std::isfinite(req.search_budget_s) || !std::isfinite(req.optimizer_budget_s)) {
    err = "search and optimizer budgets must be positive and finite";
  } else if (req.others.size() > 10000 || req.static_boxes.size() > 100000) {
    err = "too many obstacles in the request";
  } else if (!std::isfinite(req.terminal_hold_s) || req.terminal_hold_s > 60.0) {
    err = "request terminal_hold_s must be finite and at most 60 s";
  } else if (req.guide.size() > 100000) {
    err = "guide has more than 100000 points";
  }
  for (size_t i = 0; err.empty() && i < req.guide.size(); ++i) {
    if (!req.guide[i].allFinite()) err = "guide[" + std::to_string(i) + "] is not finite";
  }
  return err;
}

std::string objectsError(const PlanRequest& req, const PlannerOptions& o) {
  std::string err;
  for (size_t i = 0; err.empty() && i < req.others.size(); ++i) {
    err = validateTrajectory(req.others[i], i);
  }
  for (size_t i = 0; err.empty() && i < req.static_boxes.size(); ++i) {
    const Box& b = req.static_boxes[i];
    if (!b.center.allFinite() || !b.half_extent.allFinite() || (b.half_extent.array() < 0).any()) {
      err = "static_boxes[" + std::to_string(i) + "] is not finite or has a negative size";
    }
  }
  if (err.empty() && ((req.v.cwiseAbs().array() > o.v_max.array() * (1.0 + 1e-9)).any() ||
                      (req.a.cwiseAbs().array() > o.a_max.array() * (1.0 + 1e-9)).any())) {
    err = "initial velocity or acceleration exceeds the limits";
  }
  return err;
}

// The workspace: the nominal box of the agent's centre (nominal_ws) and the box the plan is
// held to (plan_ws); the first problem with them, or "".
std::string workspaceError(const PlanRequest& req, const PlannerOptions& o,
                           const Workspace& nominal_ws, const Workspace& plan_ws) {
  if (std::string e = req.workspace.validate(); !e.empty()) return e;
  if (std::string e2 = nominal_ws.validate(); !e2.empty()) {
    return "workspace shrunk by the half-extent: " + e2;
  }
  if (!plan_ws.validate().empty()) {
    return "workspace is narrower than the agent's box plus twice workspace_margin";
  }
  if (const double depth = nominal_ws.depthOutside(req.p, Vec3::Zero());
      depth > o.workspace_start_tolerance) {
    std::ostringstream os;
    os << "start lies " << depth << " m outside the workspace (tolerance "
       << o.workspace_start_tolerance << " m)";
    return os.str();
  }
  return {};
}

std::string invalidRequest(const PlanRequest& req, const PlannerOptions& o,
                           const Workspace& nominal_ws, const Workspace& plan_ws) {
  std::string err = o.validate();
  if (err.empty()) err = requestError(req);
  if (err.empty()) err = objectsError(req, o);
  if (err.empty()) err = workspaceError(req, o, nominal_ws, plan_ws);
  return err;
}

// The local goal g (step 2): along the guide when there is one (where it leaves S), else the
// straight projection; moved onto the rest point's box (plan_ws) when outside the workspace.
Vec3 localGoal(const PlanRequest& req, const PlannerOptions& o, double radius,
               const Workspace& plan_ws, bool* is_terminal) {
  const Vec3 d = req.p;
  const Vec3 to_goal = req.terminal_goal - d;
  const double dist = to_goal.norm();
  Vec3 g_raw;
  if (req.guide.size() >= 2) {
    g_raw = guideExit(req.guide, d, radius, req.static_boxes, o.half_extent);
    *is_terminal = (g_raw - req.terminal_goal).norm() <= 1e-9;
  } else {
    *is_terminal = dist <= radius;
    g_raw = *is_terminal ? req.terminal_goal : Vec3(d + to_goal * (radius / dist));
  }
  return g_raw.cwiseMax(plan_ws.min).cwiseMin(plan_ws.max);
}

// The box of the intervals: plan_ws, widened on each face the start lies beyond just enough to
// contain the start and the basis points of the first interval with the free points held at
// q_2 (what the initial state alone implies; MINVO points reach a little beyond the control
// points); the rest point is held to plan_ws itself: a start in the margin or slightly
// outside can be planned from, and the plan comes back in. The intervals get half the margin
// more room than the rest point: an agent at rest on the rest point's box can lift off (the
// basis points of a first interval that starts at rest reach a little below the start).
Workspace intervalWorkspace(const OptimizerProblem& op, const PlannerOptions& o,
                            const Workspace& nominal_ws) {
  const Vec3& d = op.center;
  Workspace interval_ws = nominal_ws.shrunk(Vec3::Constant(0.5 * o.workspace_margin));
  Mat34 Q;
  Q << op.q0, op.q1, op.q2, op.q2;
  const Mat34 P = Q * SplineMaps(op.num_pol, op.dt, o.basis).pos[0];
  for (int k = 0; k < 3; ++k) {  // only on the faces the start itself is beyond
    const double room = 0.5 * o.workspace_margin;  // as on the box: lift-off from rest
    if (d[k] < interval_ws.min[k]) {
      interval_ws.min[k] = std::min(d[k], P.row(k).minCoeff()) - room;
    }
    if (d[k] > interval_ws.max[k]) {
      interval_ws.max[k] = std::max(d[k], P.row(k).maxCoeff()) + room;
    }
  }
  return interval_ws;
}

// The optimization problem (step 3: time allocation; without its pairs) to the local goal g.
OptimizerProblem optimizerProblem(const PlanRequest& req, const PlannerOptions& o, double radius,
                                  const Vec3& g, const Workspace& nominal_ws,
                                  const Workspace& plan_ws) {
  const Vec3 d = req.p;
  double tmin = 0.0;
  for (int k = 0; k < 3; ++k) {
    tmin = std::max(tmin, minimumTime1D(d[k], req.v[k], g[k], o.v_max[k], o.a_max[k]));
  }
  const double duration = std::max(o.min_duration, o.alloc_factor * tmin);
  const int M = o.num_pol;
  OptimizerProblem op;
  op.num_pol = M;
  op.dt = duration / M;
  initialControlPoints(req.p, req.v, req.a, op.dt, &op.q0, &op.q1, &op.q2);
  op.goal = g;
  op.center = d;
  op.radius = radius;
  op.v_max = o.v_max;
  op.a_max = o.a_max;
  op.basis = o.basis;
  op.omega = o.omega;
  op.workspace = intervalWorkspace(op, o, nominal_ws);
  op.rest_workspace = plan_ws;
  return op;
}

// The enclosures of the other objects per interval (step 4): hulls[hull_of_pair[k]] is the set
// of object pairs[k].second over interval pairs[k].first (num_pol: the rest point). Static
// boxes share one hull across intervals.
struct Enclosures {
  std::vector<Points3> hulls;
  std::vector<std::pair<int, int>> pairs;  // (interval, object)
  std::vector<int> hull_of_pair;
  int dropped = 0;  // (object, interval) pairs that cannot reach S
};

class EnclosureBuilder {
 public:
  EnclosureBuilder(const PlanRequest& req, const PlannerOptions& o, const OptimizerProblem& op,
                   double hold)
      : req_(req), o_(o), M_(op.num_pol), dt_(op.dt), hold_(hold) {
    // An object is dropped for an interval when its set cannot reach the cube around S (with
    // 1% slack, as the sphere constraint is accepted to 1e-2 in squared-radius units).
    lo_ = op.center.array() - 1.01 * op.radius;
    hi_ = op.center.array() + 1.01 * op.radius;
  }
  Enclosures build() {
    out_.hulls.reserve((req_.others.size() + req_.static_boxes.size()) * M_);
    for (size_t i = 0; i < req_.others.size(); ++i) addOther(i);
    for (size_t b = 0; b < req_.static_boxes.size(); ++b) addBox(b);
    out_.hull_of_pair.resize(out_.pairs.size());
    int h = 0;
    for (size_t k = 0; k < out_.pairs.size(); ++k) {
      const bool is_static = out_.pairs[k].second >= static_cast<int>(req_.others.size());
      if (!is_static || out_.pairs[k].first == 0) out_.hull_of_pair[k] = h++;
      else out_.hull_of_pair[k] = out_.hull_of_pair[k - 1];
    }
    return std::move(out_);
  }

 private:
  bool reachesS(const Points3& C) const {
    const Vec3 cmin = C.rowwise().minCoeff(), cmax = C.rowwise().maxCoeff();
    return (cmax.array() >= lo_.array()).all() && (cmin.array() <= hi_.array()).all();
  }
  // C as the set of object `obj` over interval j, when it reaches S.
  void add(Points3 C, int j, size_t obj) {
    if (!reachesS(C)) {
      ++out_.dropped;
      return;
    }
    out_.hulls.push_back(std::move(C));
    out_.pairs.emplace_back(j, static_cast<int>(obj));
  }
  // A dynamic obstacle whose motion over the whole window, inflated as its sampled sets are
  // (half-extents and the largest chord bound), misses the cube has no set that reaches it:
  // it is dropped before anything is sampled. (Agents' MINVO points can lie outside that box.)
  bool missesS(const OtherTrajectory& ot, const Vec3& inflate) const {
    if (ot.kind != TrajectoryKind::kDynamicObstacle) return false;
    const double ta = req_.t_in, tb = req_.t_in + M_ * dt_ + hold_;
    Vec3 blo, bhi, acc;
    trajectoryBounds(ot.trajectory, ta, tb, &blo, &bhi, &acc);
    const double h = std::max(o_.gamma, (tb - ta) / 1000.0);
    const Vec3 grow = inflate + acc * (h * h / 8.0) + Vec3::Constant(1e-9);
    return ((bhi + grow).array() < lo_.array()).any() || ((blo - grow).array() > hi_.array()).any();
  }
  void addOther(size_t i) {
    const OtherTrajectory& ot = req_.others[i];
    const Vec3 inflate = ot.half_extent + o_.half_extent;
    if (missesS(ot, inflate)) {
      out_.dropped += M_ + (hold_ > 0.0 ? 1 : 0);
      return;
    }
    for (int j = 0; j < M_; ++j) {
      const double ta = req_.t_in + j * dt_, tb = req_.t_in + (j + 1) * dt_;
      add(ot.kind == TrajectoryKind::kAgent
              ? minvoEnclosure(ot.trajectory, inflate, ta, tb)
              : sampledEnclosure(ot.trajectory, inflate, ta, tb, o_.gamma),
          j, i);
    }
    // The rest point where the plan ends: the agent holds there until a later plan is
    // committed. It must stay clear of the rest of every other agent's trajectory (the
    // deconfliction check tests the same, checkSeparated), and of a dynamic obstacle for
    // terminal_hold_s.
    const double tf = req_.t_in + M_ * dt_;
    if (ot.kind == TrajectoryKind::kAgent) {
      add(restEnclosure(ot.trajectory, inflate, tf), M_, i);
    } else if (hold_ > 0.0) {
      add(sampledEnclosure(ot.trajectory, inflate, tf, tf + hold_, o_.gamma), M_, i);
    }
  }
  void addBox(size_t b) {
    Points3 C = boxEnclosure(req_.static_boxes[b], o_.half_extent);
    if (!reachesS(C)) {
      out_.dropped += M_;
      return;
    }
    out_.hulls.push_back(std::move(C));
    for (int j = 0; j < M_; ++j) out_.pairs.emplace_back(j, static_cast<int>(req_.others.size() + b));
  }

  const PlanRequest& req_;
  const PlannerOptions& o_;
  const int M_;
  const double dt_, hold_;
  Vec3 lo_, hi_;
  Enclosures out_;
};

// The search's problem over the same enclosures; the pairs into op (step 5's input).
// slot_of_pair[k]: the index of pair k's set within sp.hulls[j].
SearchProblem searchProblem(const PlanRequest& req, const Enclosures& en, OptimizerProblem* op,
                            std::vector<int>* slot_of_pair) {
  const int M = op->num_pol;
  SearchProblem sp;
  sp.num_pol = M;
  sp.dt = op->dt;
  sp.q0 = op->q0;
  sp.q1 = op->q1;
  sp.q2 = op->q2;
  sp.goal = op->goal;
  sp.center = op->center;
  sp.radius = op->radius;
  sp.v_max = op->v_max;
  sp.a_max = op->a_max;
  sp.basis = op->basis;
  sp.workspace = op->workspace;
  sp.rest_workspace = op->rest_workspace;
  sp.hulls.assign(M + 1, {});
  sp.kinds.assign(M + 1, {});
  slot_of_pair->resize(en.pairs.size());
  for (size_t k = 0; k < en.pairs.size(); ++k) {
    const int j = en.pairs[k].first;
    (*slot_of_pair)[k] = static_cast<int>(sp.hulls[j].size());
    const Points3* hull = &en.hulls[en.hull_of_pair[k]];
    sp.hulls[j].push_back(hull);
    const size_t obj = static_cast<size_t>(en.pairs[k].second);
    sp.kinds[j].push_back(obj >= req.others.size() ? SearchProblem::HullKind::kStatic
                          : req.others[obj].kind == TrajectoryKind::kAgent
                              ? SearchProblem::HullKind::kAgent
                              : SearchProblem::HullKind::kDynamicObstacle);
    op->pairs.push_back({j, hull});
  }
  return sp;
}

// Initial planes: from the search where separable, else a plane between the centroids.
std::vector<Plane> initialPlanes(const OptimizerProblem& op, const Enclosures& en,
                                 const std::vector<int>& slot_of_pair, const SearchResult& search) {
  const int M = op.num_pol;
  std::vector<Plane> planes0(en.pairs.size());
  const SplineMaps maps(M, op.dt, op.basis);
  for (size_t k = 0; k < en.pairs.size(); ++k) {
    const int j = en.pairs[k].first;
    if (search.separable[j][slot_of_pair[k]]) {
      planes0[k] = search.planes[j][slot_of_pair[k]];
      continue;
    }
    Mat34 Q = Mat34::Zero();
    for (int m = 0; m < 4 && j + m <= M + 2; ++m) Q.col(m) = search.q[j + m];
    const Vec3 a = (Q * maps.pos[j]).rowwise().mean();
    const Vec3 b = en.hulls[en.hull_of_pair[k]].rowwise().mean();
    Vec3 nrm = b - a;
    const double len = std::max(1e-3, nrm.norm());
    nrm /= len;
    const double scale = 4.0 / len;  // margin of 1 at a quarter of the distance
    planes0[k].n = nrm * scale;
    planes0[k].d = -nrm.dot(0.5 * (a + b)) * scale;
  }
  return planes0;
}

// The optimization (step 6) from the search's path, its result verified (else the search's
// path, when complete and verified) into res; false when neither holds (res says why).
bool optimize(const PlanRequest& req, const PlannerOptions& o, const OptimizerProblem& op,
              const std::vector<Plane>& planes0, PlanResult* res) {
  const auto to = Clock::now();
  OptimizerResult opt = optimizeTrajectory(op, res->search.q, planes0, o.optimizer,
                                           req.optimizer_budget_s);
  res->opt_ms = msSince(to);
  res->opt_evaluations = opt.evaluations;
  res->optimizer = opt;
  std::vector<Vec3> q_final;
  std::string why = opt.feasible ? verifyCandidate(op, opt.q, opt.planes, o.verify_tol)
                                 : "optimizer found no feasible iterate";
  if (why.empty()) {
    q_final = opt.q;
    res->planes = opt.planes;
    res->cost = opt.cost;
  } else if (res->search.complete &&
             verifyCandidate(op, res->search.q, planes0, o.verify_tol).empty()) {
    q_final = res->search.q;
    res->planes = planes0;
    res->used_search_guess = true;
    OptimizerOptions oo;
    res->cost = TrajectoryNlp(op, oo).objective(TrajectoryNlp(op, oo).pack(q_final, planes0).data(),
                                                nullptr);
  } else {
    res->status = opt.timed_out ? PlanStatus::kDeadline : PlanStatus::kOptimizerInfeasible;
    res->message = "optimizer: " + why + " (" + opt.message + ")";
    return false;
  }
  res->spline = ClampedBSpline(req.t_in, op.dt, q_final);
  res->trajectory = res->spline.toPiecewise();
  return true;
}

}  // namespace

PlanResult Planner::planAt(const PlanRequest& req, double radius) {
  const auto t0 = Clock::now();
  PlanResult res;
  const PlannerOptions& o = options_;
  const Workspace nominal_ws = req.workspace.shrunk(o.half_extent);
  const Workspace plan_ws = nominal_ws.shrunk(Vec3::Constant(o.workspace_margin));
  if (std::string err = invalidRequest(req, o, nominal_ws, plan_ws); !err.empty()) {
    res.status = PlanStatus::kInvalidRequest;
    res.message = err;
    return res;
  }
  // Local goal, time allocation and the enclosures (steps 2-4).
  const Vec3 g = localGoal(req, o, radius, plan_ws, &res.goal_is_terminal);
  res.local_goal = g;
  OptimizerProblem op = optimizerProblem(req, o, radius, g, nominal_ws, plan_ws);
  const double hold = req.terminal_hold_s >= 0.0 ? req.terminal_hold_s : o.terminal_hold_s;
  const Enclosures en = EnclosureBuilder(req, o, op, hold).build();
  res.dropped_pairs = en.dropped;
  std::vector<int> slot_of_pair;
  const SearchProblem sp = searchProblem(req, en, &op, &slot_of_pair);
  res.pairs.reserve(en.pairs.size());
  for (const auto& pr : en.pairs) res.pairs.emplace_back(pr.first, pr.second);
  res.setup_ms = msSince(t0);

  // --- Octopus Search (step 5) ---
  const auto ts = Clock::now();
  SearchOptions so = o.search;
  so.limit_margin = o.optimizer.limit_margin;  // a complete path is feasible for the optimizer
  res.search = octopusSearch(sp, so, req.search_budget_s, &lp_);
  res.search_ms = msSince(ts);
  res.search_nodes = res.search.nodes_expanded;
  if (!res.search.found_any) {
    res.status = PlanStatus::kSearchFailed;
    res.message = res.search.timed_out ? "search: time budget reached before any valid node"
                                       : "search: no control point passes the checks";
    res.total_ms = msSince(t0);
    return res;
  }
  const std::vector<Plane> planes0 = initialPlanes(op, en, slot_of_pair, res.search);
  if (!optimize(req, o, op, planes0, &res)) {
    res.total_ms = msSince(t0);
    return res;
  }
  res.status = PlanStatus::kSuccess;
  res.message = res.used_search_guess ? "search path (optimizer result infeasible)" : "optimized";
  res.total_ms = msSince(t0);
  return res;
}

}  // namespace mader
