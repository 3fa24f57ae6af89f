#include "mader/commit_ack.hpp"

#include <algorithm>
#include <cmath>

namespace mader {

void AckTracker::ack(int peer, uint64_t seq, uint64_t committed_seq) {
  Acked& a = acked_[peer];
  if (seq > a.seq) {
    a.seq = seq;
    a.committed_seq = committed_seq;
  } else if (seq == a.seq && seq > 0) {
    a.committed_seq = std::min(a.committed_seq, committed_seq);
  }
}

std::vector<int> AckTracker::missing(uint64_t seq, const std::function<bool(int)>& alive,
                                     const Holds& holds) const {
  std::vector<int> out;
  for (const auto& [peer, a] : acked_) {
    const bool counts = a.seq >= seq && (!holds || holds(peer, a.committed_seq));
    if (!counts && alive(peer)) out.push_back(peer);
  }
  return out;
}

bool AckTracker::complete(uint64_t seq, const std::function<bool(int)>& alive,
                          const Holds& holds) const {
  return missing(seq, alive, holds).empty();
}

CommitHorizon::CommitHorizon(double delta_dc, size_t window, double factor, double cap)
    : delta_dc_(delta_dc), factor_(factor), cap_(std::max(cap, delta_dc)),
      window_(std::max<size_t>(window, 1)) {}

double CommitHorizon::value() const {
  double longest = 0.0;
  for (double w : waits_) longest = std::max(longest, w);
  const double base = std::max(delta_dc_, factor_ * longest);
  return std::min(cap_, base * backoff_);
}

void CommitHorizon::committed(double ack_wait) {
  waits_.push_back(std::max(0.0, ack_wait));
  while (waits_.size() > window_) waits_.pop_front();
  backoff_ = 1.0;
}

void CommitHorizon::missed() { backoff_ = std::min(backoff_ * 2.0, 64.0); }

double conflictBackoff(int consecutive, double horizon, double u) {
  if (consecutive <= 0 || !(horizon > 0) || !(u > 0)) return 0.0;
  const double scale = std::min(std::ldexp(1.0, std::min(consecutive, 4) - 1), 8.0);
  return std::min(u, 1.0) * scale * horizon;
}

}  // namespace mader
