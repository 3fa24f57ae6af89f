// What the agent's parts need from the world around them: a transport (the DDS topics, or an
// in-memory bus in the tests) and a clock (the shared simulation clock, or a fake one). The
// parts take decisions; these two only move data and tell the time.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mader/types.hpp"
#include "mader/samples.hpp"

namespace mader::agent {

// How one replanning iteration ended (the runtime's own enum; the DDS edge maps it to the wire
// constants of mader_msgs.idl).
enum class Outcome {
  kCommitted,
  kSearchFailed,
  kOptimizerInfeasible,
  kDeadline,
  kCheckFailed,
  kRecheckFailed,
  kOverBudget,
  kInvalid,
  kDelayCheckFailed,  // robust mode: a conflict arrived within delta_DC
  kAckMissing,        // robust mode: a live peer did not acknowledge before the deadline
  kEmergencyCommit,   // robust mode: committed with acknowledgements missing (obstacle threat)
  // The escape (docs/safety.md), an iteration of its own after a plan that did not commit, or
  // instead of one when there is no time for it:
  kEscapeCommitted,   // an escape plan was committed
  kEscapeNone,        // no escape plan is clearer of the obstacles than the committed one
  kEscapeRejected,    // the escape plan found was not committed (check, recheck, delay check, time)
};
// Whether the iteration's plan was committed (normally, in an emergency, or an escape).
inline bool committed(Outcome o) {
  return o == Outcome::kCommitted || o == Outcome::kEmergencyCommit ||
         o == Outcome::kEscapeCommitted;
}

// What the agent reports of itself on the state topic.
enum class Status { kWaiting, kFlying, kGoal, kStopped };

// The statistics of one replanning iteration: the figures (wall times in ms, delta t in s of
// simulation, counters) with the outcome and the mode.
struct IterationStats : IterationFigures {
  Outcome outcome = Outcome::kInvalid;
  bool robust = false;
};

// One received sample: decoded at the edge (reject says why it could not be, and then msg is
// not to be used) and the writer (DDS publication handle) it came from.
template <typename T>
struct Received {
  Reject reject = Reject::kNone;
  T msg;
  uint64_t writer = 0;
};

// The agent's topics. Writes may come from any thread; each take is called from the receiving
// thread only.
class Transport {
 public:
  virtual ~Transport() = default;

  virtual void writeTrajectory(const TrajectorySample& m) = 0;
  virtual void writeAck(const AckSample& m) = 0;
  virtual void writeState(const StateSample& m, Status status) = 0;
  virtual void writeStats(const IterationStats& s) = 0;
  // A restarted agent asks the others for its own last committed trajectory.
  virtual void writeRecoverRequest(int id, uint64_t nonce) = 0;
  // The answer to a recover request: a trajectory of the restarted agent as this one holds it.
  virtual void writeRecoverReply(const TrajectorySample& m) = 0;

  // Blocks for at most wall_s seconds of wall time, or until something arrives.
  virtual void wait(double wall_s) = 0;
  using OnTrajectory = std::function<void(const Received<TrajectorySample>&)>;
  using OnAck = std::function<void(const Received<AckSample>&)>;
  using OnGoal = std::function<void(const Received<GoalSample>&)>;
  virtual void takeTrajectories(const OnTrajectory& f) = 0;
  virtual void takeAcks(const OnAck& f) = 0;
  virtual void takeGoals(const OnGoal& f) = 0;
  // Ids of agents whose last committed trajectory is asked for (malformed requests are dropped
  // at the edge).
  virtual void takeRecoverRequests(const std::function<void(int id)>& f) = 0;
  virtual void takeRecoverReplies(const OnTrajectory& f) = 0;
  // Static maps, as the bytes of an OcTree::writeBinary.
  virtual void takeMaps(const std::function<void(const std::vector<uint8_t>&)>& f) = 0;

  // Whether the writer with this handle is still matched (false once gone or its lease has
  // expired), on the trajectory and on the acknowledgement topic.
  virtual bool trajectoryWriterAlive(uint64_t writer) = 0;
  virtual bool ackWriterAlive(uint64_t writer) = 0;
  // This agent's own trajectory writer.
  virtual uint64_t ownTrajectoryWriter() = 0;
};

// Time: simulation time (shared by every process of a run), wall time (for budgets and
// computation figures) and the calling thread's CPU time (how much of a core the computation
// got).
class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now() const = 0;                // simulation time (s)
  virtual void sleepFor(double sim_s) = 0;       // a simulation duration
  virtual double wallNow() const = 0;            // monotonic wall time (s)
  virtual void sleepForWall(double wall_s) = 0;  // a wall duration
  virtual double rate() const = 0;               // simulation seconds per wall second
  virtual double cpuNow() const = 0;             // CPU time of the calling thread (s)
};

}  // namespace mader::agent
