#include "mader_agent/failure_dumps.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "mader_io/plan_json.hpp"

namespace mader::agent {

const char* outcomeName(Outcome o) {
  switch (o) {
    case Outcome::kCommitted: return "committed";
    case Outcome::kSearchFailed: return "search_failed";
    case Outcome::kOptimizerInfeasible: return "optimizer_infeasible";
    case Outcome::kDeadline: return "deadline";
    case Outcome::kCheckFailed: return "check_failed";
    case Outcome::kRecheckFailed: return "recheck_failed";
    case Outcome::kOverBudget: return "over_budget";
    case Outcome::kInvalid: return "invalid";
    case Outcome::kDelayCheckFailed: return "delay_check_failed";
    case Outcome::kAckMissing: return "ack_missing";
    case Outcome::kEmergencyCommit: return "emergency_commit";
    case Outcome::kEscapeCommitted: return "escape_committed";
    case Outcome::kEscapeNone: return "escape_none";
    case Outcome::kEscapeRejected: return "escape_rejected";
  }
  return "unknown";
}

FailureDumps::FailureDumps(std::string dir, int cap, int agent_id)
    : dir_(std::move(dir)), cap_(cap), agent_(agent_id) {
  if (cap_ < 1) throw std::runtime_error("--dump-cap must be >= 1");
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec || !std::filesystem::is_directory(dir_)) {
    throw std::runtime_error("--dump-failures: cannot create directory '" + dir_ + "'" +
                             (ec ? ": " + ec.message() : std::string()));
  }
}

bool FailureDumps::wants(Outcome o) const {
  return !committed(o) && written(o) < cap_;
}

std::string FailureDumps::write(const IterationStats& st, const PlannerOptions& options,
                                const PlanRequest& request, const PlanResult& r) {
  io::PlanDump d;
  d.agent = agent_;
  d.iteration = st.iteration;
  d.t = st.t;
  d.outcome = outcomeName(st.outcome);
  d.status = toString(r.status);
  d.message = r.message;
  d.setup_ms = r.setup_ms;
  d.search_ms = r.search_ms;
  d.opt_ms = r.opt_ms;
  d.total_ms = r.total_ms;
  d.iteration_ms = st.total_ms;
  d.search_nodes = r.search_nodes;
  d.fallback_used = r.fallback_used;
  d.rejections = r.search.rejections;
  d.options = options;
  d.request = request;
  char name[96];
  std::snprintf(name, sizeof name, "agent-%04d-iter-%08llu-%s.json", agent_,
                static_cast<unsigned long long>(st.iteration), d.outcome.c_str());
  const std::string path = (std::filesystem::path(dir_) / name).string();
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << io::writePlanDump(d);
    f.close();
    if (!f) throw std::runtime_error("--dump-failures: cannot write '" + path + "'");
  }
  ++written_[static_cast<size_t>(st.outcome)];
  return path;
}

int FailureDumps::writtenTotal() const {
  int n = 0;
  for (int w : written_) n += w;
  return n;
}

std::string FailureDumps::summary() const {
  std::string s;
  for (size_t i = 0; i < written_.size(); ++i) {
    if (written_[i] == 0) continue;
    s += (s.empty() ? "" : ", ") + std::string(outcomeName(static_cast<Outcome>(i))) + " " +
         std::to_string(written_[i]);
  }
  return s;
}

}  // namespace mader::agent
