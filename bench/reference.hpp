// The converged reference of mader-bench: per problem, the best cost any backend reached with a
// long run from the same search start (docs/bench.md, "The converged reference"). Computed once
// with --make-reference and committed; a run with --reference reports, per suite and backend,
// the cost it flies as a ratio to it.
#pragma once

#include <limits>
#include <map>
#include <string>
#include <vector>

namespace mader::bench {

inline constexpr const char* kReferenceSchema = "mader-bench-reference";
inline constexpr int kReferenceVersion = 1;

// One set of problems: a suite at one seed, basis and terminal hold, or a folder of dumps.
struct ReferenceEntry {
  // Per problem (index in the suite, or position of the file in `files`): the best cost, NaN
  // when no backend's long run passed the dense check; and which backend found it.
  std::vector<double> cost;
  std::vector<std::string> by;
  std::vector<std::string> files;  // dumps only: the file names, sorted
};

struct Reference {
  std::map<std::string, ReferenceEntry> entries;
  // How it was computed (budgets, backends, caps), kept for the reader.
  std::map<std::string, std::string> settings;
};

// "dynamic/minvo/hold=1.5/seed=1"; dumps: "dumps:NAME/hold=dumped".
std::string suiteKey(const std::string& suite, const std::string& basis, double hold, unsigned seed);
std::string dumpsKey(const std::string& name);

// Merges a newly computed entry into `ref`: per problem the lower of the two costs (and its
// backend); problems beyond the old entry's are appended. Dumps are matched by file name.
void mergeReference(const std::string& key, const ReferenceEntry& fresh, Reference* ref);

// Both return an error message ("" on success); a missing file is an error for reading.
std::string loadReference(const std::string& path, Reference* out);
std::string saveReference(const std::string& path, const Reference& ref);

// The cost a run flew as a ratio to the reference: +inf for a failure (it flew no plan of its
// own this iteration), NaN when the problem has no reference.
double costRatio(bool success, double cost, double reference);

struct RatioSummary {
  int referenced = 0;    // problems with a reference
  int failures = 0;      // of them, failed (ratio +inf)
  double median = std::numeric_limits<double>::quiet_NaN();
  double p95 = std::numeric_limits<double>::quiet_NaN();
  double below = 0.0;    // smallest ratio (< 1: the run beat the reference)
};
RatioSummary summarizeRatios(const std::vector<double>& ratios);

}  // namespace mader::bench
