// Robust mode's acknowledged commit (docs/faults-design.md, "Acknowledged commit"): a
// candidate is committed only once every live peer has acknowledged that it stored it, and the
// horizon of the start point follows how long those acknowledgements take. Pure: the process
// layer supplies liveness and the clock.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <vector>

namespace mader {

// Who has acknowledged which of the own messages. A peer becomes a member with its first
// acknowledgement, to anyone (an agent that never acknowledges anything, such as one that does
// not run the protocol, is never waited for).
//
// An acknowledgement also says which of the peer's own trajectories was its last committed one
// when it stored the candidate (`committed_seq`); it counts only once that trajectory (or a
// later one) is in the own store, so that whatever the peer committed before it knew of the
// candidate has been checked against it (docs/faults-design.md, "Emergency commits").
class AckTracker {
 public:
  // Does the own store hold the committed trajectory `committed_seq` of `peer`, or a later one?
  using Holds = std::function<bool(int peer, uint64_t committed_seq)>;

  // `peer` acknowledged the own message `seq` (it holds that candidate in its store) when its
  // last committed trajectory was `committed_seq`; seq 0 only makes it a member (it was seen
  // acknowledging to someone else). Of several acknowledgements of one seq the lowest
  // committed_seq is kept (the first one is the evidence; later copies only repeat it).
  void ack(int peer, uint64_t seq, uint64_t committed_seq = 0);
  // True when every member for which alive(peer) holds has acknowledged `seq` or a later one
  // and, when `holds` is given, holds(peer, committed_seq of that acknowledgement) is true.
  bool complete(uint64_t seq, const std::function<bool(int)>& alive,
                const Holds& holds = nullptr) const;
  // The live members whose acknowledgement of `seq` is not in (or does not count yet).
  std::vector<int> missing(uint64_t seq, const std::function<bool(int)>& alive,
                           const Holds& holds = nullptr) const;
  size_t members() const { return acked_.size(); }

  struct Acked {
    uint64_t seq = 0;            // newest acknowledged own seq (0: only known as a member)
    uint64_t committed_seq = 0;  // the peer's last committed seq when it acknowledged it
  };
  // What `peer` has acknowledged (nullptr: not a member).
  const Acked* find(int peer) const {
    auto it = acked_.find(peer);
    return it == acked_.end() ? nullptr : &it->second;
  }

 private:
  std::map<int, Acked> acked_;  // peer -> newest acknowledged seq
};

// How far ahead the start point of a new plan lies in robust mode: at least delta_DC, and at
// least `factor` times the longest of the last `window` acknowledgement waits (publication of
// the candidate to its last acknowledgement). A missed deadline doubles it (up to `cap`) until
// the next commit.
class CommitHorizon {
 public:
  explicit CommitHorizon(double delta_dc, size_t window = 5, double factor = 1.1,
                         double cap = 2.0);
  double value() const;
  // The candidate was committed; its acknowledgements were complete `ack_wait` s after it was
  // published.
  void committed(double ack_wait);
  // The deadline passed before every acknowledgement was in.
  void missed();

 private:
  double delta_dc_, factor_, cap_;
  size_t window_;
  std::deque<double> waits_;
  double backoff_ = 1.0;
};

// Two agents whose candidates conflict both abandon them, and in a symmetric situation (two
// agents face to face) they would do so again on every iteration. After the k-th such
// abandonment in a row an agent waits u * min(2^(k-1), 8) * horizon before it replans (u
// uniform in [0, 1), drawn by the caller): the first to come back gets its candidate out and
// the other plans around it. Waiting is safe (the committed trajectory is flown meanwhile).
double conflictBackoff(int consecutive, double horizon, double u);

}  // namespace mader
