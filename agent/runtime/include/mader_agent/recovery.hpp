// Recovery after a restart: the vehicle kept flying its last committed trajectory while the
// process was down; the new process asks the others for it (every agent keeps it as a
// constraint) and goes on from it (docs/faults-design.md, "Crashes and restarts").
#pragma once

#include <atomic>
#include <optional>

#include "mader_dds/wire.hpp"

namespace mader::agent {

class Clock;
class Inbox;
class Transport;

// What the receiving side does with the agent's own trajectories while it recovers: the
// newest committed one relayed by the others is where the vehicle is. Not locked by itself
// (the Inbox owns it).
class Recovery {
 public:
  explicit Recovery(bool active) : active_(active) {}
  bool active() const { return active_; }
  // One of the own trajectories, relayed (or echoed back). Returns true when it was taken
  // (recovering, committed and newer than what was found so far).
  bool offer(const dds::TrajectoryMsg& m);
  bool found() const { return found_.has_value(); }
  // Ends the recovery; the newest committed trajectory found, if any.
  std::optional<dds::TrajectoryMsg> finish();

 private:
  bool active_;
  std::optional<dds::TrajectoryMsg> found_;
};

struct RecoveryTiming {
  double timeout = 5.0;    // s (wall): how long to ask
  double period = 0.2;     // s (wall) between requests
  double linger = 0.2;     // s (wall): once one reply is in, others may still be on their way
  double settle = 2.2;     // s (wall) after recovering, before the first commit
};

// The procedure: asks every `period` until a reply is in or `timeout` passes, waits `linger`
// for newer replies, then installs the newest as the committed trajectory (Inbox::resume), and
// waits `settle` (the others take this process's writer as the owner of the id only once the
// crashed one's lease has expired). Returns the recovered trajectory, or nothing when none came
// (or `running` turned false).
std::optional<dds::TrajectoryMsg> recover(int id, const RecoveryTiming& timing, Inbox* inbox,
                                          Transport* transport, Clock* clock,
                                          const std::atomic<bool>& running);

}  // namespace mader::agent
