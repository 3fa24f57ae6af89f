#include "mader_agent/recovery.hpp"

#include <algorithm>

#include "mader_agent/inbox.hpp"
#include "mader_agent/vehicle_memory.hpp"

namespace mader::agent {

bool Recovery::offer(const TrajectorySample& m) {
  if (!active_) return false;
  // With the vehicle's memory the answers add nothing: it is written before every message
  // goes out, so its last seq covers every seq sent (a higher one in an answer is forged).
  if (from_memory_) return false;
  max_seq_ = std::max(max_seq_, m.seq);
  if (!m.committed) return false;
  if (found_ && m.seq <= found_->seq) return false;
  found_ = m;
  return true;
}

void Recovery::offerMemory(const VehicleMemory& m) {
  if (!active_) return;
  found_ = m.committed;
  from_memory_ = true;
  max_seq_ = std::max({max_seq_, m.committed.seq, m.last_seq});
}

std::optional<TrajectorySample> Recovery::finish() {
  active_ = false;
  std::optional<TrajectorySample> r = std::move(found_);
  found_.reset();
  return r;
}

std::optional<TrajectorySample> recover(int id, const RecoveryTiming& timing, Inbox* inbox,
                                          Transport* transport, Clock* clock,
                                          const std::atomic<bool>& running,
                                          const VehicleMemory* memory) {
  // The vehicle's memory, when there is one, is the answer; the others are asked only without
  // it.
  if (memory != nullptr) inbox->lock().recovery().offerMemory(*memory);
  const double w_end = clock->wallNow() + timing.timeout;
  uint64_t nonce = 0;
  bool got = false;
  while (memory == nullptr && running && clock->wallNow() < w_end) {
    transport->writeRecoverRequest(id, ++nonce);
    clock->sleepForWall(timing.period);
    if (inbox->lock().recovery().found()) {
      got = true;
      break;
    }
  }
  // Replies may still be on their way: give them a moment, the newest wins.
  if (got) clock->sleepForWall(timing.linger);
  std::optional<TrajectorySample> own_last;
  {
    Inbox::Guard g = inbox->lock();
    const uint64_t seen = g.recovery().maxSeq();
    own_last = g.recovery().finish();
    if (own_last) g.resume(*own_last, seen);
  }
  if (!own_last || !running) {
    inbox->lock().recovery().closeRelays();
    return own_last;
  }
  // The others take this process's writer as the owner of the id only once the crashed one's
  // lease has expired (SenderBinding): until then the vehicle keeps flying what it had
  // committed, and nothing new is committed. The requests go on meanwhile, for the others'
  // trajectories (an agent that went down before this one came back is heard of only so).
  const double settle_end = clock->wallNow() + timing.settle;
  double next_request = clock->wallNow();
  while (running && clock->wallNow() < settle_end) {
    if (clock->wallNow() >= next_request) {
      transport->writeRecoverRequest(id, ++nonce);
      next_request = clock->wallNow() + timing.settle_period;
    }
    clock->sleepForWall(0.02);
  }
  inbox->lock().recovery().closeRelays();
  return own_last;
}

}  // namespace mader::agent
