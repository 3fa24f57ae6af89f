// Planning problems as JSON: everything Planner::plan needs (PlannerOptions and PlanRequest)
// and the dump of one agent iteration that failed (mader-agent --dump-failures), read back by
// mader-bench --problems-from. The format is in docs/planner.md, "Replaying failed iterations".
//
// Each struct's fields are listed once, in a fields() function that both directions use, so a
// new field is one line there. Reading is strict: a missing field, an unknown field, a value of
// the wrong type, or a number that is not finite (NaN and infinities are written as null) throw
// PlanJsonError with the path of the field ("request.others[2].trajectory.times[4]: ...").
// Doubles are written in their shortest exact form, so a problem reads back bit for bit.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "mader/planner.hpp"

namespace mader::io {

class PlanJsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr const char* kDumpSchema = "mader-plan-dump";
inline constexpr int kDumpVersion = 2;  // 2: the request has its guide and hold

// One planning problem with what became of it where it was recorded.
struct PlanDump {
  std::string schema = kDumpSchema;
  int version = kDumpVersion;
  int agent = 0;               // the agent's id
  std::uint64_t iteration = 0; // the agent's iteration number (from 1)
  double t = 0.0;              // simulation time at the end of the iteration (s)
  std::string outcome;         // the iteration's outcome (agent outcome names: "search_failed", ...)
  std::string status;          // the planner's status (toString(PlanStatus))
  std::string message;         // the planner's message
  double setup_ms = 0.0, search_ms = 0.0, opt_ms = 0.0, total_ms = 0.0;  // the planner's times
  double iteration_ms = 0.0;   // the whole iteration (plan, check, commit)
  long search_nodes = 0;       // nodes the search expanded
  bool fallback_used = false;  // the result came from the retry with a smaller sphere
  SearchRejections rejections; // the search's counts (both searches when retried)
  PlannerOptions options;
  PlanRequest request;
};

nlohmann::json toJson(const PlannerOptions& o);
nlohmann::json toJson(const PlanRequest& r);
nlohmann::json toJson(const SearchRejections& r);
nlohmann::json toJson(const PlanDump& d);
// Throw PlanJsonError. Reading a dump also checks its schema and version.
PlannerOptions plannerOptionsFromJson(const nlohmann::json& j);
PlanRequest planRequestFromJson(const nlohmann::json& j);
SearchRejections rejectionsFromJson(const nlohmann::json& j);
PlanDump planDumpFromJson(const nlohmann::json& j);

// The text of a dump (one line of JSON and a newline), and a dump read from text.
// readPlanDump throws PlanJsonError for bad JSON (a truncated file) or a bad dump.
std::string writePlanDump(const PlanDump& d);
PlanDump readPlanDump(const std::string& text);
// The same from a file; errors start with the file's path.
PlanDump loadPlanDump(const std::string& path);

}  // namespace mader::io
