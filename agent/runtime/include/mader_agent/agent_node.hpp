// The agent's threads: the receiving thread (waits on the transport, hands everything to the
// Inbox), the state publisher (~100 Hz from the committed trajectory), the replanning loop
// (Recovery after a restart, then CommitController iterations, paced) and the threat watch
// (CommitController::watch every 50 ms of simulation time, whatever the planner does). The
// threads only move data and call the parts: every decision is in Inbox, Outbox, Recovery and
// CommitController.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <ostream>

#include "mader_agent/agent_config.hpp"
#include "mader_agent/commit_controller.hpp"
#include "mader_agent/failure_dumps.hpp"
#include "mader_agent/inbox.hpp"
#include "mader_agent/transport.hpp"
#include "mader_sim/clock.hpp"

namespace mader::agent {

// The simulation clock of the run (sim::SimClock), the process's steady clock and the calling
// thread's CPU clock (CLOCK_THREAD_CPUTIME_ID).
class SimulationClock : public Clock {
 public:
  SimulationClock(double epoch, double rate, double offset);
  double now() const override;
  void sleepFor(double sim_s) override;
  double wallNow() const override;
  void sleepForWall(double wall_s) override;
  double rate() const override { return clock_.rate(); }
  double cpuNow() const override;

 private:
  sim::SimClock clock_;
};

class AgentNode {
 public:
  // The node runs while *running holds (a signal handler, or a test, turns it false).
  AgentNode(const AgentConfig& config, Transport* transport, Clock* clock, PlanFunction plan,
            std::atomic<bool>* running);

  // With config.dump_failures set, the first plan of every iteration that does not commit is
  // written there (FailureDumps); the directory is created here (std::runtime_error when it
  // cannot be).
  // Runs until *running turns false: recovery (with config.recover), then the replanning loop.
  // Returns 0, or 1 when recovery found no committed trajectory (then *running is set false).
  // What the agent has to say at the end (rejected samples, fault counters, acknowledgement
  // waits) goes to `log`.
  int run(std::ostream& log);

  Inbox& inbox() { return inbox_; }
  const CommitController& controller() const { return controller_; }
  // Iterations run so far, and how many of them committed (normally or in an emergency).
  uint64_t iterations() const { return iterations_; }
  uint64_t commits() const { return commits_; }

 private:
  void receiveLoop(const std::atomic<bool>& running);
  void publishLoop(const std::atomic<bool>& running);
  void watchLoop(const std::atomic<bool>& running);
  void report(std::ostream& log);
  // One iteration's statistics out, and counted.
  void publishStats(const IterationStats& st);
  // The planner wrapped so that it keeps the iteration's first request and result (dumps).
  PlanFunction capturing(PlanFunction plan);
  void dumpIfFailed(const Iteration& it, std::ostream& log);

  struct Capture {
    bool have = false;
    PlanRequest request;
    PlanResult result;
  };

  const AgentConfig& c_;
  Transport* transport_;
  Clock* clock_;
  std::optional<FailureDumps> dumps_;
  std::unique_ptr<Capture> capture_;
  Inbox inbox_;
  CommitController controller_;
  std::atomic<bool>* running_;
  std::atomic<uint64_t> iterations_{0}, commits_{0};
};

}  // namespace mader::agent
