// The deconfliction's checks as the agent runs them: check and recheck, and robust mode's
// delay check (docs/faults-design.md, after RMADER): rounds
// of the planner's check of what arrived (delayCheckTail) and of its verdict
// (delayCheckVerdict), with waits on the injected clock between them.
#pragma once

#include <functional>
#include <vector>

#include "mader/deconfliction.hpp"
#include "mader_agent/transport.hpp"

namespace mader::agent {

// Check and recheck of a new plan (paper section VI) as the agent runs them. `c0` is the
// store's arrival counter at the snapshot the plan was made from. `arrivals()` returns the
// counter now and `storedSince(c)` the trajectories stored after c; the caller takes its lock
// inside them. The check (checkPlan) tests everything stored since the snapshot against the
// plan; the recheck (recheck) then fails if anything arrived while the check ran.
CommitDecision checkAndRecheck(long c0, const PiecewisePolynomial& plan,
                               const Vec3& own_half_extent, double gamma, SeparatorLP* lp,
                               const std::function<long()>& arrivals,
                               const std::function<std::vector<StoredTrajectory>(long)>& storedSince);

// The candidate `plan` was published at t_pub; from then on everything stored after counter
// `c0` is checked against it as it arrives. `ready()` says whether every acknowledgement is in
// (asked every round, so the caller may note when it turns true); `arrivals()` returns the
// store's arrival counter and `storedSince(c)` the trajectories stored after c (the caller
// takes its lock inside them); between rounds it sleeps on `clock` (delayCheckPause, at most
// 5 ms of simulation time). Returns kDelayCheckFailed at the first conflict, otherwise
// delayCheckVerdict's kCommit (t >= t_end = t_pub + delta_DC and ready()) or kAckMissing
// (t_deadline passed first). *c_last is the counter up to which arrivals were checked: the
// caller, under its lock, checks whatever was stored after it (delayCheckTail) and commits
// only if that passes too.
CommitDecision delayCheck(Clock* clock, long c0, const PiecewisePolynomial& plan,
                          const Vec3& own_half_extent, double gamma, SeparatorLP* lp, double t_end,
                          double t_deadline, const std::function<bool()>& ready,
                          const std::function<long()>& arrivals,
                          const std::function<std::vector<StoredTrajectory>(long)>& storedSince,
                          long* c_last);

}  // namespace mader::agent
