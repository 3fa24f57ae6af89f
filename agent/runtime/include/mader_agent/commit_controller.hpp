// The decisions of one replanning iteration (docs/runtime.md, "One replanning iteration"; robust
// mode in docs/faults-design.md): where the plan starts, what it is planned against, check and
// recheck and the commit (MADER), or the candidate, the delay check, the acknowledged commit and
// emergency commits (robust mode), then the pacing and backoff of the next iteration. The
// planner, the clock and the shared state (Inbox) are injected, so a unit test drives it with
// a fake planner, a fake clock and a fake transport.
#pragma once

#include <atomic>
#include <functional>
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
  double next = 0.0;     // simulation time at which the next iteration may start
};

class CommitController {
 public:
  CommitController(const AgentConfig& config, Inbox* inbox, Clock* clock, PlanFunction plan,
                   const std::atomic<bool>* running);

  // One iteration, from the clock's now.
  Iteration step();

  void setHook(std::function<void(Phase)> hook) { hook_ = std::move(hook); }
  long emergencies() const { return emergencies_; }
  long detours() const { return standoff_.detours(); }
  double horizon() const { return horizon_.value(); }
  // s: publication of each acknowledged commit's candidate to its last acknowledgement.
  const std::vector<double>& ackWaits() const { return ack_waits_; }

 private:
  void at(Phase p) {
    if (hook_) hook_(p);
  }

  const AgentConfig& c_;
  Inbox* inbox_;
  Clock* clock_;
  PlanFunction plan_;
  const std::atomic<bool>* running_;
  std::function<void(Phase)> hook_;
  SeparatorLP check_lp_;
  double last_iteration_;
  uint64_t iteration_ = 0;
  CommitHorizon horizon_;     // robust mode: the start point lies beyond the delay check and acks
  std::vector<double> ack_waits_;
  int conflicts_in_a_row_ = 0;  // candidates abandoned in the delay check since the last commit
  StandoffMonitor standoff_;    // right-hand detour out of face-to-face standoffs
  std::mt19937_64 backoff_rng_;
  long emergencies_ = 0;
};

// The outcome of a plan that did not succeed, or kCommitted for one that did (the check decides
// what becomes of it).
Outcome outcomeOf(PlanStatus s);

}  // namespace mader::agent
