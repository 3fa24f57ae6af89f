#include "mader_agent/commit_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mader/deconfliction.hpp"
#include "mader/escape.hpp"
#include "mader/statistics.hpp"
#include "mader_agent/delay_check.hpp"
#include "mader_sim/fault_shim.hpp"

namespace mader::agent {

Outcome outcomeOf(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSuccess: return Outcome::kCommitted;
    case PlanStatus::kSearchFailed: return Outcome::kSearchFailed;
    case PlanStatus::kOptimizerInfeasible: return Outcome::kOptimizerInfeasible;
    case PlanStatus::kDeadline: return Outcome::kDeadline;
    case PlanStatus::kInvalidRequest: return Outcome::kInvalid;
  }
  return Outcome::kInvalid;
}

CommitController::CommitController(const AgentConfig& c, Inbox* inbox, Clock* clock,
                                   PlanFunction plan, const std::atomic<bool>* running)
    : c_(c),
      inbox_(inbox),
      clock_(clock),
      plan_(std::move(plan)),
      running_(running),
      last_iteration_(c.delta_t_min / c.alpha),
      horizon_(c.delta_dc),
      guide_(c.guide_options),
      backoff_rng_(sim::deriveSeed(c.fault_seed, c.id, 4)) {}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The escape looks this far ahead for clearance, as far as the obstacles' predictions go (the
// obstacle process predicts 6 s ahead).
constexpr double kEscapeLookahead = 6.0;
// Boxes of the static map the global guide is planned through, at most (coarser depths beyond).
constexpr size_t kGuideMaxBoxes = 4096;
// s added to the safe window: iteration times vary more than the last ones show.
constexpr double kWindowMargin = 0.5;
// Iterations remembered for the expected iteration time.
constexpr size_t kDurationWindow = 20;
// s: the time an escape needs, once computed and (robust mode) delay-checked, to move aside.
constexpr double kMoveAside = 0.75;
// s: how long the watch keeps a threat test's answer while nothing new arrives (well inside the
// escape's lookahead, kEscapeLookahead, less the longest window).
constexpr double kWatchReuse = 0.5;

}  // namespace

double CommitController::expectedIteration() const {
  if (durations_.empty()) return c_.delta_t_max;
  return std::max(c_.delta_t_min, quantile(durations_, 0.9));
}

double CommitController::nextCommit() const {
  // The next plan commits, at the earliest, once the next iteration has run; robust mode adds
  // its delay check and the wait for acknowledgements (the commit horizon).
  return 2.0 * expectedIteration() + c_.delta_t_min + (c_.robust ? horizon_.value() : 0.0);
}

double CommitController::safeWindow() const { return nextCommit() + kWindowMargin; }

double CommitController::urgentWindow() const {
  return std::max(0.05, 4.0 * escape_s_) + (c_.robust ? c_.delta_dc : 0.0) + kMoveAside;
}

double CommitController::terminalHold() const {
  // Configured: as configured. Else as long as the next plan takes to commit, at the earliest
  // (the next iteration and δt_min), at most the configured value: beyond that, the escape
  // looks after the rest point.
  // Robust mode keeps its hold: commits there wait for acknowledgements, and an emergency
  // commit (without them) follows an obstacle's threat, so a shorter hold means more commits
  // that peers across a partition never see (an agent met another in the partition run).
  // The margin of the safe window is left out: iteration times that vary more than the last
  // ones show are the threat watch's to cover, which escapes when a hit on the rest comes
  // within its urgent window whatever the planner does (docs/safety.md, "The terminal hold").
  if (c_.hold_configured || c_.robust) return c_.planner.terminal_hold_s;
  return std::min(c_.planner.terminal_hold_s, nextCommit());
}

double CommitController::threatHit(const PiecewisePolynomial& traj, double t0) {
  // Dynamic obstacles, and the committed trajectories of agents that committed before this
  // agent's last commit: MADER's check and recheck should have kept those apart, and a conflict
  // with one means the two commits raced (each missed the other's message in flight, as on a
  // starved machine). The later of the two is the one to get out of the way.
  std::vector<OtherTrajectory> threats;
  const double own_commit = traj.startTime();
  for (const StoredTrajectory& s : inbox_->lock().store().arrivedSince(0)) {
    const bool racing_agent =
        s.kind == TrajectoryKind::kAgent && s.committed && s.stamp <= own_commit;
    if (s.kind != TrajectoryKind::kDynamicObstacle && !racing_agent) continue;
    threats.push_back(s.other());
  }
  if (threats.empty()) return kInf;
  const SampledWorld world(threats, {}, t0, t0 + kEscapeLookahead, 0.02);
  const SampledWorld::Hit h = world.firstHit(traj, c_.planner.half_extent, Workspace::unbounded());
  return std::min(h.obstacle < world.predictionEnd() ? h.obstacle : kInf, h.agent);
}

void CommitController::fillCounters(IterationStats* st) {
  st->t = clock_->now();
  const InboxCounters k = inbox_->lock().counters();
  st->rejected = static_cast<uint32_t>(k.rejected);
  st->late = static_cast<uint32_t>(k.late);
  st->fault_handed = static_cast<uint32_t>(k.fault_handed);
  st->fault_dropped = static_cast<uint32_t>(k.fault_dropped);
  st->fault_delayed = static_cast<uint32_t>(k.fault_delayed);
  st->fault_duplicated = static_cast<uint32_t>(k.fault_duplicated);
}

long CommitController::snapshot(const PiecewisePolynomial& committed, double t_a, const Vec3& g,
                                PlanRequest* req) {
  long c0 = 0;
  bool plan_guide = false;
  std::vector<Box> guide_boxes;
  uint64_t guide_map = 0;
  {
    Inbox::Guard lock = inbox_->lock();
    req->t_in = t_a;
    req->p = committed.position(t_a);
    req->v = committed.velocity(t_a);
    req->a = committed.acceleration(t_a);
    req->others = lock.store().snapshot();
    c0 = lock.store().arrivals();
    req->static_boxes = lock.boxesNear(req->p, c_.planner.radius + 1.0, c_.max_map_boxes);
    if (c_.guide && lock.hasMap() && guide_.stale(req->p, g, lock.mapVersion(), t_a, req->static_boxes,
                                                   c_.planner.half_extent)) {
      // The map's boxes over the guide's grid (the box around A and the goal, widened by the
      // grid's margin), read once per guide; the search itself runs outside the lock.
      const Vec3 lo = req->p.cwiseMin(g).array() - c_.guide_options.margin;
      const Vec3 hi = req->p.cwiseMax(g).array() + c_.guide_options.margin;
      guide_boxes = lock.boxesNear(0.5 * (lo + hi), 0.5 * (hi - lo).maxCoeff(), kGuideMaxBoxes);
      guide_map = lock.mapVersion();
      plan_guide = true;
    }
  }
  if (plan_guide) {
    guide_.update(planGuide(guide_boxes, c_.workspace, c_.planner.half_extent, req->p, g,
                            c_.guide_options),
                  g, guide_map, t_a);
  }
  req->terminal_goal = standoff_.planningGoal(g);
  // During a standoff detour the local goal is the detour point itself.
  if (c_.guide && !standoff_.detouring()) req->guide = guide_.path();
  req->workspace = c_.workspace;
  req->terminal_hold_s = terminalHold();
  return c0;
}

namespace {

// The trajectories of `v` but the dynamic obstacles'.
std::vector<StoredTrajectory> withoutObstacles(std::vector<StoredTrajectory> v) {
  v.erase(std::remove_if(
              v.begin(), v.end(),
              [](const StoredTrajectory& s) { return s.kind == TrajectoryKind::kDynamicObstacle; }),
          v.end());
  return v;
}

std::vector<StoredTrajectory> everything(std::vector<StoredTrajectory> v) { return v; }

}  // namespace

double CommitController::commit(const Attempt& a, IterationStats* st) {
  return c_.robust ? commitRobust(a, st) : commitMader(a, st);
}

bool CommitController::checkAndRecheckPlan(
    const Attempt& a,
    const std::function<std::vector<StoredTrajectory>(std::vector<StoredTrajectory>)>& relevant,
    IterationStats* st, long* c_seen) {
  st->outcome = Outcome::kCommitted;
  // Check everything stored since the snapshot against the new plan, then recheck.
  const double wc = clock_->wallNow();
  const CommitDecision d = checkAndRecheck(
      a.c0, a.plan, c_.planner.half_extent, c_.planner.gamma, &check_lp_,
      [&] {
        *c_seen = inbox_->lock().store().arrivals();
        return *c_seen;
      },
      [&](long c) { return relevant(inbox_->lock().store().arrivedSince(c)); });
  st->check_ms = 1e3 * (clock_->wallNow() - wc);
  if (d == CommitDecision::kCheckFailed) st->outcome = Outcome::kCheckFailed;
  if (d == CommitDecision::kRecheckFailed) st->outcome = Outcome::kRecheckFailed;
  return d == CommitDecision::kCommit;
}

bool CommitController::stillBetter(const Attempt& a) {
  const double now = clock_->now();
  return threatHit(joinAt(a.bar->committed, now, a.plan), now) >
         std::min(threatHit(a.bar->committed, now), a.bar->horizon);
}

double CommitController::publication(const Attempt& a, bool* ok, IterationStats* st) {
  const double t_pub = clock_->now();
  st->cpu_ms = 1e3 * (clock_->cpuNow() - a.cpu0);  // read inside the wall span
  st->total_ms = 1e3 * (clock_->wallNow() - a.w0);
  if (*ok && t_pub + a.dc >= a.plan.startTime()) {
    *ok = false;
    st->outcome = Outcome::kOverBudget;
  }
  return t_pub;
}

void CommitController::commitAt(Inbox::Guard& lock, double t, const PiecewisePolynomial& plan,
                                const Vec3& g) {
  lock.setCommitted(joinAt(lock.committed(), t, plan));
  lock.outbox().publish(lock.committed(), true, t, t);
  standoff_.committed(t, plan.position(plan.startTime()), plan.position(plan.endTime()), g);
  ++commits_made_;
}

double CommitController::commitMader(const Attempt& a, IterationStats* st) {
  // An escape is checked against the agents only: MADER's guarantee between agents must hold
  // for it as for any plan. Against the obstacles it is a best effort (it need not be clear,
  // only clear for longer than the committed trajectory), and the obstacles' refreshed
  // predictions arriving meanwhile would reject nearly every escape in a dense world; it is
  // held to still being the better one against the newest predictions instead (below).
  // (Robust mode checks an escape against everything: commitRobust.)
  const bool best_effort = a.bar != nullptr;
  const auto relevant = best_effort ? withoutObstacles : everything;
  long c_seen = 0;  // the counter the recheck compared against
  bool ok = checkAndRecheckPlan(a, relevant, st, &c_seen);
  if (ok && best_effort && !stillBetter(a)) {
    ok = false;
    st->outcome = Outcome::kRecheckFailed;
  }
  at(Phase::kChecked);
  Inbox::Guard lock = inbox_->lock();
  // Publishing happens under the receiver's lock: a trajectory that arrived between the
  // recheck and here is caught as well (the window of the paper's recheck is closed).
  if (ok && (!best_effort ? lock.store().arrivals() != c_seen
                          : !relevant(lock.store().arrivedSince(c_seen)).empty())) {
    ok = false;
    st->outcome = Outcome::kRecheckFailed;
  }
  const double t_pub = publication(a, &ok, st);
  if (ok) commitAt(lock, t_pub, a.plan, a.goal);
  return t_pub;
}

double CommitController::commitRobust(const Attempt& a, IterationStats* st) {
  // An escape is checked against everything, as any plan: one that passes its delay check may
  // be committed in an emergency, without the acknowledgements, and across a partition that
  // let escapes through that an agent on the other side never saw (two agents met in a
  // partition run).
  long c_seen = 0;  // the counter the recheck compared against
  bool ok = checkAndRecheckPlan(a, everything, st, &c_seen);
  at(Phase::kChecked);
  Inbox::Guard lock = inbox_->lock();
  // Publishing happens under the receiver's lock: a trajectory that arrived between the
  // recheck and here is caught as well (the window of the paper's recheck is closed).
  if (ok && lock.store().arrivals() != c_seen) {
    ok = false;
    st->outcome = Outcome::kRecheckFailed;
  }
  const double t_pub = publication(a, &ok, st);
  if (!ok) return t_pub;
  // Publish the candidate, check it against everything that arrives for delta_DC and until
  // every live peer has acknowledged it, and commit only then.
  const uint64_t cand_seq =
      lock.outbox().publish(joinAt(lock.committed(), t_pub, a.plan), false, t_pub, t_pub);
  {
    Inbox::Guard released = std::move(lock);  // the delay check runs without the lock
  }
  at(Phase::kPublished);
  settleCandidate(a, cand_seq, t_pub, c_seen, st);
  return t_pub;
}

void CommitController::settleCandidate(const Attempt& a, uint64_t cand_seq, double t_pub,
                                       long c_seen, IterationStats* st) {
  const PiecewisePolynomial& plan = a.plan;
  const Vec3& he = c_.planner.half_extent;
  const double gamma = c_.planner.gamma;
  const double t_a = plan.startTime();
  double t_acked = -1.0;  // when the last acknowledgement was in
  auto ready = [&] {
    if (!c_.acks) return true;
    const bool all = inbox_->lock().acknowledged(cand_seq);
    if (all && t_acked < 0) t_acked = clock_->now();
    return all;
  };
  auto arrivals = [&] { return inbox_->lock().store().arrivals(); };
  auto storedSince = [&](long c) { return inbox_->lock().store().arrivedSince(c); };
  long c_last = c_seen;
  // The commit must come before t_A, where the candidate leaves the committed path (a
  // commit later than that is over budget, below).
  const double t_deadline = std::max(t_a - 0.01, t_pub + c_.delta_dc);
  const CommitDecision dd = delayCheck(clock_, c_seen, plan, he, gamma, &check_lp_,
                                       t_pub + c_.delta_dc, t_deadline, ready, arrivals,
                                       storedSince, &c_last);
  // The wait can be long (the commit horizon grows while acknowledgements go missing), and
  // the watch does not act meanwhile: a threat that came up during it counts as one from
  // the start.
  bool threat = a.threat;
  if (dd == CommitDecision::kAckMissing && !threat) {
    const double now = clock_->now();
    const PiecewisePolynomial flying = inbox_->lock().committed();
    threat = threatHit(flying, now) < now + safeWindow();
  }
  Inbox::Guard relock = inbox_->lock();
  bool ok = true, emergency = false;
  if (dd == CommitDecision::kAckMissing) {
    if (ack_trace_) {
      ack_trace_("t=" + std::to_string(clock_->now()) + " candidate seq " +
                 std::to_string(cand_seq) + " published at " + std::to_string(t_pub) +
                 ", deadline " + std::to_string(t_deadline) + ": missing\n" +
                 relock.ackWaitReport(cand_seq));
    }
    horizon_.missed();
    // Nothing in conflict arrived: with an obstacle about to hit, commit anyway.
    emergency = threat && delayCheckTail(plan, he, gamma, &check_lp_,
                                         relock.store().arrivedSince(c_last));
    ok = emergency;
    st->outcome = emergency ? Outcome::kEmergencyCommit : Outcome::kAckMissing;
  } else if (dd != CommitDecision::kCommit ||
             !delayCheckTail(plan, he, gamma, &check_lp_, relock.store().arrivedSince(c_last))) {
    ok = false;
    st->outcome = Outcome::kDelayCheckFailed;
  }
  const double t_c = clock_->now();
  if (ok && t_c >= t_a) {
    ok = false;
    st->outcome = Outcome::kOverBudget;
  }
  if (ok && emergency) ++emergencies_;
  if (ok && c_.acks && !emergency) {
    horizon_.committed(t_acked - t_pub);
    ack_waits_.push_back(t_acked - t_pub);
  }
  if (!ok) relock.outbox().dropCandidate();
  // Shutting down: nothing new is committed.
  if (ok && running_->load()) commitAt(relock, t_c, plan, a.goal);
}

IterationStats CommitController::escape(double t1, const PiecewisePolynomial& committed,
                                        const Vec3& g, double threat_at) {
  IterationStats st;
  st.id = c_.id;
  st.iteration = ++iteration_;
  st.robust = c_.robust;
  const double w0 = clock_->wallNow(), cpu0 = clock_->cpuNow();
  // The start point leaves time for the escape's own computation (a few times the last one's,
  // from t1 to its publication) and, in robust mode, for the delay check.
  const double allowance = std::max(0.05, 4.0 * escape_s_);
  const double t_a = t1 + allowance + (c_.robust ? c_.delta_dc : 0.0);
  st.delta_t = allowance;
  PlanRequest req;
  const long c0 = snapshot(committed, t_a, g, &req);
  EscapeRequest er;
  er.t_in = req.t_in;
  er.p = req.p;
  er.v = req.v;
  er.a = req.a;
  er.goal = req.terminal_goal;
  er.others = std::move(req.others);
  er.static_boxes = std::move(req.static_boxes);
  er.workspace = req.workspace;
  EscapeOptions eo;
  eo.num_pol = c_.planner.num_pol;
  eo.v_max = c_.planner.v_max;
  eo.a_max = c_.planner.a_max;
  eo.half_extent = c_.planner.half_extent;
  eo.lookahead = kEscapeLookahead;
  const EscapeResult res = planEscape(er, eo);
  st.search_ms = res.ms;
  // The span counts from t1, the threat test that called for the escape included: with
  // hundreds of predictions that test, and the commit's own tests below, take longer than the
  // escape's search: with an allowance for the search alone, 5 to 25 escapes a run in the
  // 250-obstacle corridor were published after their start point (over budget, not committed;
  // docs/safety.md, "The escape's allowance").
  escape_s_ = std::max(1e-3, clock_->now() - t1);
  at(Phase::kPlanned);
  // Only a plan that stays clear longer than the committed one is worth committing (any plan
  // found is clear of every agent, so it always is when the threat is a racing agent).
  const double committed_clear = std::min(threat_at, res.horizon);
  if (!res.found || res.clear_until <= committed_clear) {
    st.outcome = Outcome::kEscapeNone;
    st.cpu_ms = 1e3 * (clock_->cpuNow() - cpu0);  // read inside the wall span
    st.total_ms = 1e3 * (clock_->wallNow() - w0);
  } else {
    const EscapeBar bar{committed, res.horizon};
    const double t_pub = commit(Attempt{res.trajectory, c0, /*threat=*/true,
                                        c_.robust ? c_.delta_dc : 0.0, g, w0, cpu0, &bar},
                                &st);
    escape_s_ = std::max(escape_s_, t_pub - t1);
    if (agent::committed(st.outcome)) {
      st.outcome = Outcome::kEscapeCommitted;
      ++escapes_;
    } else {
      if (st.outcome == Outcome::kOverBudget) ++escapes_late_;
      st.outcome = Outcome::kEscapeRejected;
    }
  }
  fillCounters(&st);
  return st;
}

std::optional<IterationStats> CommitController::watch() {
  if (!c_.escape) return std::nullopt;
  std::unique_lock<std::mutex> hold(mu_, std::try_to_lock);
  if (!hold.owns_lock() || std::isnan(away_since_) || !running_->load()) return std::nullopt;
  const double now = clock_->now();
  long arrivals = 0;
  Vec3 span;
  {
    Inbox::Guard lock = inbox_->lock();
    arrivals = lock.store().arrivals();
    span = Vec3(lock.committed().startTime(), lock.committed().endTime(), 0.0);
  }
  const bool late = now - away_since_ > expectedIteration();
  const double window = late ? std::max(safeWindow(), urgentWindow()) : urgentWindow();
  // The first hit from t0 is the first from now as long as it lies ahead and the data are the
  // same; a clear answer covers the lookahead from t0, at most kWatchReuse less than a fresh
  // test's from now. The test copies every stored trajectory (250 obstacles in the corridor):
  // run every 50 ms, it would take the planner's CPU.
  const bool same = arrivals == watch_arrivals_ && span == watch_committed_ &&
                    now - watch_t0_ < kWatchReuse && watch_hit_ >= now;
  if (same && watch_hit_ >= now + window) return std::nullopt;
  // Else tested afresh (a hit within the window is always retested before it is acted on).
  PiecewisePolynomial committed;
  Vec3 g;
  {
    Inbox::Guard lock = inbox_->lock();
    committed = lock.committed();
    g = lock.goal();
    arrivals = lock.store().arrivals();  // before the test: what arrives during it is news
  }
  const double hit = threatHit(committed, now);
  watch_arrivals_ = arrivals;
  watch_committed_ = Vec3(committed.startTime(), committed.endTime(), 0.0);
  watch_t0_ = now;
  watch_hit_ = hit;
  if (hit >= now + window) return std::nullopt;
  IterationStats e = escape(now, committed, g, hit);
  ++watch_escapes_;
  if (agent::committed(e.outcome)) ++watch_commits_;
  return e;
}

struct CommitController::Observed {
  uint64_t commits = 0;  // commits_made_ when the iteration started
  PiecewisePolynomial committed;
  Vec3 goal = Vec3::Zero();
  long arrivals = 0;
  bool arrived = false;  // the committed plan ends on the goal, or the agent is at it
  Vec3 span() const { return Vec3(committed.startTime(), committed.endTime(), 0.0); }
};

CommitController::Observed CommitController::observe(double t1) {
  Observed o;
  o.commits = commits_made_;
  Inbox::Guard lock = inbox_->lock();
  o.goal = lock.goal();
  o.committed = lock.committed();
  o.arrivals = lock.store().arrivals();
  // Arrived: the committed plan ends on the goal; stop replanning, and once it is flown the
  // agent is at its goal.
  const bool arriving =
      (o.committed.position(o.committed.endTime()) - o.goal).norm() < c_.goal_tolerance;
  if (arriving && t1 >= o.committed.endTime()) lock.setStatus(Status::kGoal);
  o.arrived = arriving || lock.status() == Status::kGoal;
  return o;
}

double CommitController::threatAt(const Observed& o, double t1) {
  // While nothing new has arrived and the committed trajectory is the same, the last idle
  // iteration's answer stands.
  const bool same = o.arrived && idle_arrivals_ == o.arrivals && idle_committed_ == o.span();
  const double threat_at = !c_.escape ? kInf : same ? idle_hit_ : threatHit(o.committed, t1);
  if (o.arrived) {
    idle_arrivals_ = o.arrivals;
    idle_committed_ = o.span();
    idle_hit_ = threat_at;
  }
  return threat_at;
}

Iteration CommitController::step() {
  std::unique_lock<std::mutex> hold(mu_);
  Iteration it;
  double t1 = clock_->now();
  const Observed o = observe(t1);
  // Safety does not wait for the planner (docs/safety.md): when an obstacle's prediction meets
  // the committed trajectory sooner than a plan can be expected, escape first.
  // When it finds nothing better, the plan is tried all the same.
  // An agent on its way to its goal, or at it, rests until an obstacle's prediction comes
  // within the safe window; then it plans and escapes like a flying agent.
  const double threat_at = threatAt(o, t1);
  if (o.arrived) {
    if (threat_at >= t1 + safeWindow()) {
      it.idle = true;
      it.next = t1 + 0.05;
      away_since_ = std::numeric_limits<double>::quiet_NaN();  // resting: step() watches
      return it;
    }
    Inbox::Guard lock = inbox_->lock();
    if (lock.status() == Status::kGoal) lock.setStatus(Status::kFlying);
  }
  if (threat_at < t1 + 1.5 * expectedIteration() + c_.delta_t_min) {
    IterationStats e = escape(t1, o.committed, o.goal, threat_at);
    if (agent::committed(e.outcome)) {
      it.stats = e;
      it.next = clock_->now();
      away_since_ = it.next;
      return it;
    }
    it.has_escape = true;
    it.escape = e;
    t1 = clock_->now();  // the plan starts from here
  }
  const double t4 = planAndCommit(hold, o, t1, &it);
  pace(t1, t4, &it);
  // The plan did not commit: if the committed trajectory meets an obstacle before the next one
  // can be expected, escape now rather than after another iteration.
  if (c_.escape && !it.has_escape && !agent::committed(it.stats.outcome) && running_->load()) {
    escapeAfterFailure(o.goal, &it);
  }
  away_since_ = clock_->now();  // the wait for the next iteration
  return it;
}

double CommitController::planAndCommit(std::unique_lock<std::mutex>& hold, const Observed& o,
                                       double t1, Iteration* it) {
  const double delta_t = std::clamp(c_.alpha * last_iteration_, c_.delta_t_min, c_.delta_t_max);
  // Robust mode: a dynamic obstacle predicted to hit the committed trajectory soon makes this
  // iteration an emergency one: its start point lies only delta_DC ahead, and its candidate is
  // committed at the deadline even if acknowledgements are missing (docs/faults-design.md,
  // "Emergency commits").
  bool threat = false;
  if (c_.robust && c_.acks) {
    const std::vector<StoredTrajectory> held = inbox_->lock().store().arrivedSince(0);
    threat = !clearOfObstacles(o.committed, c_.planner.half_extent, held, t1,
                               t1 + delta_t + c_.delta_dc + c_.planner.terminal_hold_s,
                               c_.planner.gamma, &check_lp_);
  }
  const double dc = c_.robust ? (threat ? c_.delta_dc : horizon_.value()) : 0.0;
  const double t_a = t1 + delta_t + dc;
  PlanRequest req;
  const long c0 = snapshot(o.committed, t_a, o.goal, &req);
  req.search_budget_s = c_.kappa * delta_t / clock_->rate();
  req.optimizer_budget_s = c_.mu * delta_t / clock_->rate();
  const double w0 = clock_->wallNow(), cpu0 = clock_->cpuNow();
  // The planner runs without mu_: the watch looks after the committed trajectory meanwhile.
  away_since_ = clock_->now();
  hold.unlock();
  const PlanResult res = plan_(req);
  hold.lock();
  // An escape the watch committed meanwhile replaced the trajectory the plan starts on.
  const bool superseded = commits_made_ != o.commits;
  at(Phase::kPlanned);
  IterationStats& st = it->stats;
  st.id = c_.id;
  st.iteration = ++iteration_;
  st.search_ms = res.search_ms;
  st.opt_ms = res.opt_ms;
  st.delta_t = delta_t;
  st.outcome = outcomeOf(res.status);
  st.robust = c_.robust;
  double t4 = clock_->now();
  if (res.status == PlanStatus::kSuccess && !superseded) {
    t4 = commit(Attempt{res.trajectory, c0, threat, dc, o.goal, w0, cpu0}, &st);
  } else {
    if (res.status == PlanStatus::kSuccess) st.outcome = Outcome::kRecheckFailed;
    st.cpu_ms = 1e3 * (clock_->cpuNow() - cpu0);  // read inside the wall span
    st.total_ms = 1e3 * (clock_->wallNow() - w0);
  }
  // Computation of the iteration: search, optimization and check (robust mode's wait for
  // delta_DC is not computation).
  fillCounters(&st);
  return t4;
}

void CommitController::pace(double t1, double t4, Iteration* it) {
  // delta t follows the planning and checking time (t4 - t1), not the delay check's wait.
  last_iteration_ = std::max(t4 - t1, 1e-3);
  durations_.push_back(clock_->now() - t1);
  if (durations_.size() > kDurationWindow) durations_.erase(durations_.begin());
  // Pace: at most one iteration per delta_t_min of simulation time, so that many agents share
  // the cores.
  it->next = t1 + c_.delta_t_min;
  // Robust mode: a candidate abandoned for a conflict that arrived during the delay check backs
  // off for a random while (conflictBackoff), so that two agents stuck face to face do not
  // abandon their candidates against each other forever.
  if (it->stats.outcome == Outcome::kDelayCheckFailed) {
    ++conflicts_in_a_row_;
    it->next = std::max(it->next, clock_->now() + conflictBackoff(conflicts_in_a_row_,
                                                                  horizon_.value(),
                                                                  sim::uniform01(backoff_rng_)));
  } else if (agent::committed(it->stats.outcome)) {
    conflicts_in_a_row_ = 0;
  }
}

void CommitController::escapeAfterFailure(const Vec3& g, Iteration* it) {
  const double now = clock_->now();
  const PiecewisePolynomial flying = inbox_->lock().committed();
  const double hit = threatHit(flying, now);
  if (hit < now + safeWindow()) {
    it->has_escape = true;
    it->escape = escape(now, flying, g, hit);
    it->next = std::max(it->next, clock_->now());
  }
}

}  // namespace mader::agent
