// mader-agent --dump-failures DIR: the planning request of every iteration that did not commit
// (planner failures, failed checks, over budget, robust mode's abandoned candidates), written as
// JSON (mader_io/plan_json.hpp) so that mader-bench --problems-from replays it offline. At most
// `cap` files per outcome and agent, so that a long run does not fill the disk.
#pragma once

#include <array>
#include <string>

#include "mader/planner.hpp"
#include "mader_agent/transport.hpp"

namespace mader::agent {

// The outcome's name as in the run log and the dumps ("search_failed", ...).
const char* outcomeName(Outcome o);

class FailureDumps {
 public:
  // Creates `dir` (and its parents) when missing; throws std::runtime_error naming it when it
  // cannot, or when cap < 1.
  FailureDumps(std::string dir, int cap, int agent_id);

  // Whether an iteration with this outcome is dumped: not committed, and fewer than `cap` of
  // its outcome written so far.
  bool wants(Outcome o) const;

  // Writes the dump of one iteration to DIR/agent-IIII-iter-NNNNNNNN-OUTCOME.json (one line of JSON; names sort by
  // agent, then iteration) and returns its path. Throws std::runtime_error when it cannot.
  std::string write(const IterationStats& stats, const PlannerOptions& options,
                    const PlanRequest& request, const PlanResult& result);

  int written(Outcome o) const { return written_[static_cast<size_t>(o)]; }
  int writtenTotal() const;
  // "search_failed 10, deadline 2" (outcomes with a dump, in the enum's order).
  std::string summary() const;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  int cap_;
  int agent_;
  std::array<int, static_cast<size_t>(Outcome::kEmergencyCommit) + 1> written_{};
};

}  // namespace mader::agent
