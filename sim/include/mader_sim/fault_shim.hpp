// The pure core of the fault-injection shim (docs/faults-design.md): fixed delay,
// jitter, loss, duplication and reordering of trajectory messages. No DDS, no threads, no
// clock: the process layer owns one FaultShim per topic and direction, asks it when each
// message handed over at simulation time `now` is to be released, and holds the message in a
// DelayQueue until then.
//
// Randomness comes from std::mt19937_64 (whose output the C++ standard fixes) through the
// formulas below, not through std:: distributions (whose algorithms each standard library
// chooses), so that a seed gives the same schedule everywhere (up to the last bit of libm's
// log and cos).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace mader::sim {

// Largest delay, jitter parameter and hold-back accepted by FaultSpec::validate() (s).
inline constexpr double kMaxFaultDelay = 60.0;

enum class JitterKind { kNone, kUniform, kNormal, kExponential };
const char* toString(JitterKind k);  // "none", "uniform", "normal", "exponential"

// Random extra delay added to FaultSpec::delay_s, per delivered copy. param_s (s):
// - kUniform: width w, extra delay uniform in [0, w);
// - kNormal: standard deviation sigma, extra delay normal with mean 0. The total delay
//   delay_s + extra is truncated at 0 (a draw that would make it negative gives a total of 0,
//   so the total has a point mass at 0 and a mean above delay_s when sigma is comparable to it);
// - kExponential: mean m, extra delay exponential with mean m;
// - kNone: no extra delay (param_s is ignored).
struct Jitter {
  JitterKind kind = JitterKind::kNone;
  double param_s = 0.0;  // (s)
};

struct FaultSpec {
  double delay_s = 0.0;  // fixed delay added to every delivered copy (s)
  Jitter jitter;         // random extra delay per delivered copy
  double loss = 0.0;     // probability that a message is dropped (no copy delivered)
  // Probability that a message that is not lost is delivered twice; the copy gets its own,
  // independently drawn, jitter and hold-back.
  double dup = 0.0;
  // Probability that a delivered copy is held back by an extra reorder_s, so that messages
  // handed over less than reorder_s later overtake it.
  double reorder = 0.0;
  double reorder_s = 0.05;  // hold-back of a reordered copy (s)

  // Empty when valid: probabilities in [0, 1]; delay_s, jitter.param_s and reorder_s finite,
  // >= 0 and <= kMaxFaultDelay. Otherwise what is wrong, naming the field.
  std::string validate() const;
  // True when no message is ever changed (no delay, jitter, loss, duplication or reordering).
  bool none() const;
};

// Parses "delay=100ms,jitter=uniform:20ms,loss=0.1,dup=0.05,reorder=0.1:30ms" into *out.
// Items are comma-separated key=value pairs, each key at most once, surrounding spaces ignored:
//   delay=D                   D a duration: a number followed by ms or s (a bare 0 is allowed)
//   jitter=none | K:D         K one of uniform, normal, exponential; D its parameter (see Jitter)
//   loss=P, dup=P             P a probability, a plain number in [0, 1]
//   reorder=P | P:D           P the probability, D the hold-back (default 0.05 s)
// Keys not given keep their FaultSpec defaults; the empty (or all-blank) string means no faults.
// Returns empty on success; otherwise an error naming the bad item, and *out is untouched.
std::string parseFaultSpec(const std::string& text, FaultSpec* out);

// The canonical text of a valid spec, for logs and reports: parseFaultSpec reads it back to the
// same spec (durations in ms where that is exact, else in s; fields at their defaults left
// out, so the default spec gives "").
std::string formatFaultSpec(const FaultSpec& spec);

// What a FaultShim did so far, for the run report.
struct FaultCounters {
  uint64_t handed = 0;      // messages handed to schedule()
  uint64_t delivered = 0;   // release times returned (duplicates counted twice)
  uint64_t dropped = 0;     // messages lost
  uint64_t duplicated = 0;  // messages delivered twice
  uint64_t reordered = 0;   // delivered copies held back by reorder_s
  // Applied delay d of a delivered copy (release = now + d), hold-back included (s).
  double delay_sum_s = 0.0;  // sum over delivered copies
  double delay_max_s = 0.0;  // largest

  double meanDelay() const { return delivered > 0 ? delay_sum_s / delivered : 0.0; }
  // "handed=10 delivered=10 dropped=1 duplicated=1 reordered=0 delay_mean_ms=100.000
  // delay_max_ms=118.203"
  std::string summary() const;
};

// Distinct, well-mixed seeds for the shims of one run from its seed, e.g.
// deriveSeed(run_seed, agent_id, 2 * topic + direction) (splitmix64 over the three values).
uint64_t deriveSeed(uint64_t base, uint64_t a, uint64_t b = 0);

// A uniform draw in [0, 1) from the top 53 bits of one output of `rng` (the same on every
// standard library, unlike std::uniform_real_distribution).
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);  // 2^-53
}

class FaultShim {
 public:
  // `spec` should satisfy spec.validate(); an invalid one is replaced by the nearest valid one
  // (probabilities clamped to [0, 1], delays to [0, kMaxFaultDelay], NaN to 0) and error()
  // says what was wrong, so that a caller that skipped validation still gets a usable shim.
  FaultShim(const FaultSpec& spec, uint64_t seed);

  // Release times (simulation time, s) of one message handed over at `now` (finite): empty
  // when it is dropped, two when it is duplicated; ascending, each >= now. Every call consumes
  // exactly kDrawsPerMessage draws whatever happens to the message, so message k's fate depends
  // only on the seed and k: shims with the same seed and different specs see the same draws
  // (with loss alone changed, the messages both deliver get the same release times).
  std::vector<double> schedule(double now);

  const FaultSpec& spec() const { return spec_; }
  const std::string& error() const { return error_; }
  const FaultCounters& counters() const { return counters_; }
  std::string summary() const { return counters_.summary(); }

  // Draws per schedule() call: loss, duplication, then per copy (two, used or not) two for the
  // jitter and one for the hold-back.
  static constexpr int kDrawsPerMessage = 8;

 private:
  double uniform01();  // [0, 1), 53 random bits
  double copyDelay(double u_jitter1, double u_jitter2, double u_reorder, bool* held) const;

  FaultSpec spec_;
  std::string error_;
  std::mt19937_64 rng_;
  FaultCounters counters_;
};

// A partition (docs/faults-design.md): during [t0, t1) of simulation time no message passes
// between an agent of `group` and an agent outside it, in either direction. Applied by every
// receiver to what it receives, so one spec given to all agents cuts both ways.
struct Partition {
  std::vector<int> group;  // agent ids, sorted, no duplicates
  double t0 = 0.0, t1 = 0.0;
  bool active(double t) const { return t >= t0 && t < t1; }
  bool inGroup(int id) const { return std::binary_search(group.begin(), group.end(), id); }
  // True when a message from `sender` to `receiver` is cut at time t.
  bool cuts(int sender, int receiver, double t) const {
    return active(t) && inGroup(sender) != inGroup(receiver);
  }
};

// Parses "0,1,2,3@2-4" (ids, '@', the window in simulation seconds T0-T1 with T0 < T1) into
// *out. Ids as parseIdList (mader_sim/id_list.hpp) reads them. Returns empty on
// success, else what is wrong, and *out is untouched.
std::string parsePartition(const std::string& text, Partition* out);

// Items held until their release time: a min-heap by release time, first in first out among
// equal release times.
template <typename T>
class DelayQueue {
 public:
  // A NaN release time counts as -infinity (released by the next popReady).
  void push(double release, T item) {
    if (std::isnan(release)) release = -std::numeric_limits<double>::infinity();
    heap_.push_back(Entry{release, next_seq_++, std::move(item)});
    std::push_heap(heap_.begin(), heap_.end(), later);
  }

  // Removes every item with release time <= now, earliest first (FIFO among equal times), and
  // calls f(item) or, if f takes two arguments, f(release, item) on each after removing it (so
  // f may push). Returns how many items were released.
  template <typename F>
  int popReady(double now, F f) {
    int n = 0;
    while (!heap_.empty() && heap_.front().release <= now) {
      std::pop_heap(heap_.begin(), heap_.end(), later);
      Entry e = std::move(heap_.back());
      heap_.pop_back();
      ++n;
      if constexpr (std::is_invocable_v<F&, double, T&&>) {
        f(e.release, std::move(e.item));
      } else {
        f(std::move(e.item));
      }
    }
    return n;
  }

  size_t size() const { return heap_.size(); }
  bool empty() const { return heap_.empty(); }
  // Earliest release time, +infinity when empty.
  double nextRelease() const {
    return heap_.empty() ? std::numeric_limits<double>::infinity() : heap_.front().release;
  }
  void clear() { heap_.clear(); }

 private:
  struct Entry {
    double release;
    uint64_t seq;  // push order, for FIFO among equal release times
    T item;
  };
  // Heap order: the top is the entry no other is later than.
  static bool later(const Entry& a, const Entry& b) {
    return a.release > b.release || (a.release == b.release && a.seq > b.seq);
  }

  std::vector<Entry> heap_;
  uint64_t next_seq_ = 0;
};

}  // namespace mader::sim
