// The decisions of one replanning iteration (docs/runtime.md, "One replanning iteration"; robust
// mode in docs/faults-design.md): where the plan starts, what it is planned against, check and
// recheck and the commit (MADER), or the candidate, the delay check, the acknowledged commit and
// emergency commits (robust mode), then the pacing and backoff of the next iteration. The
// planner, the clock and the shared state (Inbox) are injected, so a unit test drives it with
// a fake planner, a fake clock and a fake transport.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <optional>
#include <random>
#include <vector>

#include "mader/commit_ack.hpp"
#include "mader/planner.hpp"
#include "mader/separator.hpp"
#include "mader/standoff.hpp"
#include "mader_agent/agent_config.hpp"
#include "mader_agent/inbox.hpp"
#include "mader_agent/transport.hpp"

namespace mader::agent {

using PlanFunction = std::function<PlanResult(const PlanRequest&)>;

// Points in an iteration where a test may act (deliver a message, advance the clock).
enum class Phase {
  kPlanned,    // the plan is back from the planner
  kChecked,    // check and recheck are done; the commit comes next
  kPublished,  // robust mode: the candidate is out; the delay check comes next
};

struct Iteration {
  bool idle = false;     // nothing was planned (the agent is at its goal or arriving there)
  IterationStats stats;  // when not idle
  // An escape that did not replace the plan (docs/safety.md), reported as an iteration of its
  // own: one tried before the plan and not committed, or one after a plan that was not.
  bool has_escape = false;
  IterationStats escape;
  double next = 0.0;     // simulation time at which the next iteration may start
};

class CommitController {
 public:
  CommitController(const AgentConfig& config, Inbox* inbox, Clock* clock, PlanFunction plan,
                   const std::atomic<bool>* running);

  // One iteration, from the clock's now.
  Iteration step();

  // The threat watch (docs/safety.md, "The threat watch"), for a thread of its own that calls
  // it every kWatchPeriod whatever the planner does. It acts only while step() is not deciding
  // (the planner runs, or the loop waits for the next iteration) and the agent is not resting
  // at its goal: when an obstacle's prediction meets the committed trajectory within
  // urgentWindow(), or within safeWindow() while the planner is late (the plan under way, or
  // the wait for the next iteration, has taken longer than expectedIteration()), it escapes at
  // once. Returns the escape's statistics, or nothing when it did not try. A plan that comes
  // back after the watch committed an escape is dropped (kRecheckFailed: the committed
  // trajectory it starts on is gone).
  std::optional<IterationStats> watch();
  static constexpr double kWatchPeriod = 0.05;  // s of simulation time
  // s: the least warning an escape needs: its computation (4 times the last one's, at least
  // 50 ms), robust mode's delay check, and 0.75 s to move aside.
  double urgentWindow() const;

  void setHook(std::function<void(Phase)> hook) { hook_ = std::move(hook); }
  // Called with a report of the peers waited for at every missed acknowledgement deadline.
  void setAckTrace(std::function<void(const std::string&)> f) { ack_trace_ = std::move(f); }
  long emergencies() const { return emergencies_; }
  long escapes() const { return escapes_; }
  // Escapes the watch tried, and how many of them it committed.
  long watchEscapes() const { return watch_escapes_; }
  // Escapes found but published after their start point (rejected as over budget).
  long lateEscapes() const { return escapes_late_; }
  long watchCommits() const { return watch_commits_; }
  // s of simulation time: how long an iteration is expected to take (from the last ones), and
  // how far ahead the committed trajectory must be clear of the obstacles when a plan did not
  // commit (docs/safety.md).
  double expectedIteration() const;
  // s: the earliest the next plan can commit (two expected iterations and δt_min, and in robust
  // mode the commit horizon); the safe window is that and a margin.
  double nextCommit() const;
  double safeWindow() const;
  // s: how long the next plan's rest point is kept clear of the obstacles' predictions
  // (docs/safety.md, "The terminal hold"): nextCommit(), at most the configured hold, in MADER
  // mode; the configured hold in robust mode or when the configuration sets it.
  double terminalHold() const;
  long detours() const { return standoff_.detours(); }
  // The global guide: how often it was planned, and the last one.
  const GuideTracker& guide() const { return guide_; }
  double horizon() const { return horizon_.value(); }
  // s: publication of each acknowledged commit's candidate to its last acknowledgement.
  const std::vector<double>& ackWaits() const { return ack_waits_; }

 private:
  void at(Phase p) {
    if (hook_) hook_(p);
  }
  // `bar`: the plan is an escape, which must stay clear longer than bar->committed (up to
  // bar->horizon) against the obstacles' newest predictions; it is checked against the agents
  // only (docs/safety.md).
  struct EscapeBar {
    const PiecewisePolynomial& committed;
    double horizon;
  };
  // What one commit attempt carries: the plan, which starts at its startTime() on the
  // committed trajectory, and what it was made from.
  struct Attempt {
    const PiecewisePolynomial& plan;
    long c0 = 0;          // the arrival counter of the snapshot the plan was made against
    bool threat = false;  // an obstacle is about to hit (robust mode commits at the deadline
                          // without every acknowledgement)
    double dc = 0.0;      // robust mode's time between the publication and the start point
    Vec3 goal = Vec3::Zero();
    double w0 = 0.0, cpu0 = 0.0;  // the iteration's start: wall time and the thread's CPU time
    const EscapeBar* bar = nullptr;
  };
  // Check `a.plan` and commit it: commitMader, or commitRobust in robust mode. Sets
  // st->outcome (kCommitted, kEmergencyCommit or why not), check_ms, total_ms and cpu_ms (from
  // a.w0 and a.cpu0); returns the time the publication happened (the end of the iteration's
  // computation).
  double commit(const Attempt& a, IterationStats* st);
  // MADER: check and recheck, then publish the commit under the inbox's lock.
  double commitMader(const Attempt& a, IterationStats* st);
  // Robust mode: check and recheck, publish the candidate, then the delay check and the
  // acknowledged (or emergency) commit.
  double commitRobust(const Attempt& a, IterationStats* st);
  // Robust mode, after the candidate `cand_seq` went out at t_pub (checked up to arrival
  // counter c_seen): the delay check, the wait for acknowledgements, and the commit.
  void settleCandidate(const Attempt& a, uint64_t cand_seq, double t_pub, long c_seen,
                       IterationStats* st);
  // The check of everything stored since a.c0, then the recheck; `relevant` filters what is
  // checked. Sets st->outcome (kCheckFailed, kRecheckFailed) and check_ms, and *c_seen to the
  // counter the recheck compared against; true when both passed.
  bool checkAndRecheckPlan(
      const Attempt& a,
      const std::function<std::vector<StoredTrajectory>(std::vector<StoredTrajectory>)>& relevant,
      IterationStats* st, long* c_seen);
  // The publication time (now), with st's cpu_ms and total_ms read at it; *ok turns false
  // (kOverBudget) when the start point is no longer ahead of it by a.dc.
  double publication(const Attempt& a, bool* ok, IterationStats* st);
  // Commits `plan` at t (the committed trajectory up to its start point, then the plan) and
  // publishes it, under `lock`.
  void commitAt(Inbox::Guard& lock, double t, const PiecewisePolynomial& plan, const Vec3& g);
  // Whether the escape of `a` still stays clear longer than the committed trajectory, against
  // what is held now (takes the inbox's lock: call without it).
  bool stillBetter(const Attempt& a);
  // What step() starts from: the committed trajectory, the goal, the store's arrivals, whether
  // the agent is arriving, and the commits made so far.
  struct Observed;
  Observed observe(double t1);
  // The first predicted hit on the committed trajectory from t1 (+inf without escapes); the
  // answer of the last idle iteration while nothing changed.
  double threatAt(const Observed& o, double t1);
  // The plan from t1 and its commit, into it->stats; returns t4, the end of its computation.
  double planAndCommit(std::unique_lock<std::mutex>& hold, const Observed& o, double t1,
                       Iteration* it);
  // The pacing of the next iteration (it->next), and robust mode's backoff after a conflict.
  void pace(double t1, double t4, Iteration* it);
  // The plan did not commit: an escape when the committed trajectory meets an obstacle within
  // the safe window.
  void escapeAfterFailure(const Vec3& g, Iteration* it);
  // The start point A = committed(t_a), the snapshot of the store and the static map around A,
  // the goal and the workspace, into *req; returns the store's arrival counter at the snapshot.
  long snapshot(const PiecewisePolynomial& committed, double t_a, const Vec3& g, PlanRequest* req);
  // The escape from the committed trajectory at t1 (first predicted obstacle hit at threat_at).
  IterationStats escape(double t1, const PiecewisePolynomial& committed, const Vec3& g,
                        double threat_at);
  // First time the trajectory may meet a dynamic obstacle's prediction, or the committed
  // trajectory of an agent that committed before this agent's last commit (a race), in
  // [t0, t0 + lookahead] (+inf when clear).
  double threatHit(const PiecewisePolynomial& traj, double t0);
  void fillCounters(IterationStats* st);

  const AgentConfig& c_;
  // Held by step() except while the planner runs, and by watch(): the decisions, and all that
  // they keep below, belong to one thread at a time.
  std::mutex mu_;
  // Simulation time since which the planner runs, or since which the loop waits for the next
  // iteration (step() sets it when it lets go of mu_); NaN while the agent rests at its goal.
  double away_since_ = 0.0;
  uint64_t commits_made_ = 0;  // commits by commit(), escapes included
  Inbox* inbox_;
  Clock* clock_;
  PlanFunction plan_;
  const std::atomic<bool>* running_;
  std::function<void(Phase)> hook_;
  std::function<void(const std::string&)> ack_trace_;
  SeparatorLP check_lp_;
  double last_iteration_;
  uint64_t iteration_ = 0;
  CommitHorizon horizon_;     // robust mode: the start point lies beyond the delay check and acks
  std::vector<double> ack_waits_;
  int conflicts_in_a_row_ = 0;  // candidates abandoned in the delay check since the last commit
  StandoffMonitor standoff_;    // right-hand detour out of face-to-face standoffs
  GuideTracker guide_;          // the path through the static map that local goals follow
  std::mt19937_64 backoff_rng_;
  long emergencies_ = 0;
  long escapes_ = 0;
  long watch_escapes_ = 0, watch_commits_ = 0;
  long escapes_late_ = 0;
  // The watch's last threat test, and what it was made from (as for the idle iteration, and
  // the time it looked from): kept while nothing new arrived and for at most kWatchReuse.
  long watch_arrivals_ = -1;
  Vec3 watch_committed_ = Vec3::Constant(-1.0);
  double watch_t0_ = 0.0, watch_hit_ = 0.0;
  std::vector<double> durations_;  // s (simulation) of the last iterations, newest last
  double escape_s_ = 0.02;         // s (simulation): the last escape's span, t1 to publication
  // The threat test of the last idle iteration, and what it was made from (store arrivals, the
  // committed trajectory's start and end times).
  long idle_arrivals_ = -1;
  Vec3 idle_committed_ = Vec3::Constant(-1.0);
  double idle_hit_ = 0.0;
};

// The outcome of a plan that did not succeed, or kCommitted for one that did (the check decides
// what becomes of it).
Outcome outcomeOf(PlanStatus s);

}  // namespace mader::agent
