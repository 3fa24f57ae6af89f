#include "mader_agent/delay_check.hpp"

#include <algorithm>

namespace mader::agent {

CommitDecision checkAndRecheck(long c0, const PiecewisePolynomial& plan,
                               const Vec3& own_half_extent, double gamma, SeparatorLP* lp,
                               const std::function<long()>& arrivals,
                               const std::function<std::vector<StoredTrajectory>(long)>& storedSince) {
  const long c_check = arrivals();
  const CommitDecision d = checkPlan(plan, own_half_extent, gamma, lp, c_check, storedSince(c0));
  if (d != CommitDecision::kCommit) return d;
  return recheck(c_check, arrivals());
}

CommitDecision delayCheck(Clock* clock, long c0, const PiecewisePolynomial& plan,
                          const Vec3& own_half_extent, double gamma, SeparatorLP* lp, double t_end,
                          double t_deadline, const std::function<bool()>& ready,
                          const std::function<long()>& arrivals,
                          const std::function<std::vector<StoredTrajectory>(long)>& storedSince,
                          long* c_last) {
  long c = c0;
  while (true) {
    const double t = clock->now();
    const long c_now = arrivals();
    if (c_now != c) {
      std::vector<StoredTrajectory> arrived = storedSince(c);
      // Only what was stored up to c_now: anything later is the next round's.
      arrived.erase(std::remove_if(arrived.begin(), arrived.end(),
                                   [&](const StoredTrajectory& s) { return s.arrival > c_now; }),
                    arrived.end());
      if (!delayCheckTail(plan, own_half_extent, gamma, lp, arrived)) {
        *c_last = c_now;
        return CommitDecision::kDelayCheckFailed;
      }
      c = c_now;
    }
    const bool all_in = ready();
    if (const std::optional<CommitDecision> v = delayCheckVerdict(t, t_end, t_deadline, all_in)) {
      *c_last = c;
      return *v;
    }
    clock->sleepFor(delayCheckPause(t, t_end, t_deadline));
  }
}

}  // namespace mader::agent
