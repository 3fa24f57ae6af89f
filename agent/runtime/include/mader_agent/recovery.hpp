// Recovery after a restart: the vehicle kept flying its last committed trajectory while the
// process was down; the new process asks the others for it (every agent keeps it as a
// constraint) and goes on from it (docs/faults-design.md, "Crashes and restarts").
#pragma once

#include <atomic>
#include <optional>

#include "mader/samples.hpp"

namespace mader::agent {

class Clock;
class Inbox;
class Transport;
struct VehicleMemory;

// What the receiving side does with the agent's own trajectories while it recovers (the
// answers on the recover-reply topic, and the vehicle's memory): the newest committed one is
// where the vehicle is, and the next seq must be above every seq seen of the agent, candidates
// included (a peer may hold a candidate published after the last commit; reusing its seq would
// make that peer take a new candidate for one it holds). Not locked by itself (the Inbox owns
// it).
class Recovery {
 public:
  explicit Recovery(bool active) : active_(active), relays_open_(active) {}
  bool active() const { return active_; }
  // Whether the other agents' trajectories that come with the answers are taken (from the
  // start of the recovery until closeRelays(), the end of the settling).
  bool relaysOpen() const { return relays_open_; }
  void closeRelays() { relays_open_ = false; }
  // One of the own trajectories, relayed. Returns true when it was taken as where the vehicle
  // is (recovering, committed and newer than what was found so far); any seq offered while
  // recovering counts for maxSeq().
  bool offer(const TrajectorySample& m);
  bool found() const { return found_.has_value(); }
  // The highest seq offered, candidates included (0: none).
  uint64_t maxSeq() const { return max_seq_; }
  // The vehicle's memory: where the vehicle is and the last seq used, whatever the others relay
  // (they are ignored from then on: a higher seq in an answer would be forged).
  void offerMemory(const VehicleMemory& m);
  // Ends the recovery; the newest committed trajectory found, if any.
  std::optional<TrajectorySample> finish();

 private:
  bool active_;
  bool relays_open_;
  std::optional<TrajectorySample> found_;
  bool from_memory_ = false;
  uint64_t max_seq_ = 0;
};

struct RecoveryTiming {
  double timeout = 5.0;    // s (wall): how long to ask
  double period = 0.2;     // s (wall) between requests
  double linger = 0.2;     // s (wall): once one reply is in, others may still be on their way
  double settle = 2.2;     // s (wall) after recovering, before the first commit
  double settle_period = 0.5;  // s (wall) between the requests while settling
};

// The procedure: takes the vehicle's memory when there is one (`memory`, may be null: it is
// written before every message goes out, so it is the newest and its last seq covers every seq
// sent); without it, asks the others every `period` until a reply is in or `timeout` passes,
// and waits `linger` for newer replies. Then it installs the trajectory found as the committed
// one, with the seqs going on above every seq seen (Inbox::resume), and waits
// `settle` (the others take this process's writer as the owner of the id only once the crashed
// one's lease has expired), asking every `settle_period` meanwhile, memory or not: the answers
// carry the other agents' trajectories too (Inbox::onRecoverRequest), among them those of
// agents that are down, whose vehicles nobody else speaks for. Returns the recovered
// trajectory, or nothing when none came (or `running` turned false).
std::optional<TrajectorySample> recover(int id, const RecoveryTiming& timing, Inbox* inbox,
                                          Transport* transport, Clock* clock,
                                          const std::atomic<bool>& running,
                                          const VehicleMemory* memory = nullptr);

}  // namespace mader::agent
