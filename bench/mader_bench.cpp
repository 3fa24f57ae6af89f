// mader-bench: fixed-seed suites of single-iteration planning problems, run for each basis
// and optimizer configuration. A problem counts as a success only when the planner reports
// success AND the independent dense check of problems.hpp passes. With --problems-from DIR it
// replays the requests agents dumped (mader-agent --dump-failures) instead. Either way it ends
// with the search's rejection counts per condition.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "mader/statistics.hpp"
#include "mader_cli/cli.hpp"
#include "mader_io/plan_json.hpp"
#include "problems.hpp"
#include "reference.hpp"

using namespace mader;
using json = nlohmann::ordered_json;

namespace {

struct Stats {
  double median = 0, p95 = 0, max = 0;
};

// Zeros when there is no value (the JSON has no NaN).
Stats stats(std::vector<double> v) {
  const Summary u = summarize(std::move(v));
  if (u.count == 0) return {};
  return {u.median, u.p95, u.max};
}

json toJson(const Stats& s) { return {{"median", s.median}, {"p95", s.p95}, {"max", s.max}}; }

// The search's rejection counts, one row per condition and one column per label; conditions
// that never rejected anything are left out.
void printRejections(const std::vector<std::string>& labels,
                     const std::vector<SearchRejections>& counts) {
  std::printf("\nsearch rejections (first failing condition per candidate, summed over problems)\n");
  std::vector<int> width;
  std::printf("%-16s", "condition");
  for (const std::string& l : labels) {
    width.push_back(std::max<int>(10, static_cast<int>(l.size())));
    std::printf(" %*s", width.back(), l.c_str());
  }
  std::printf("\n");
  for (size_t i = 0; i < static_cast<size_t>(Rejection::kCount); ++i) {
    const auto r = static_cast<Rejection>(i);
    bool any = false;
    for (const SearchRejections& c : counts) any = any || c[r] != 0;
    if (!any) continue;
    std::printf("%-16s", toString(r));
    for (size_t k = 0; k < counts.size(); ++k) std::printf(" %*ld", width[k], counts[k][r]);
    std::printf("\n");
  }
  std::fflush(stdout);
}

// Writes the figures to `path` (nothing when empty); the exit status.
int writeJson(const std::string& path, const json& js) {
  if (path.empty()) return 0;
  std::ofstream f(path);
  if (!f || !(f << js.dump() << "\n")) {
    std::cerr << "mader-bench: cannot write " << path << "\n";
    return 1;
  }
  return 0;
}

// The optimizer's trace of one problem, to stderr: one line per round (alternating) or AUGLAG
// outer iteration.
void printTrace(const char* suite, int index, const PlanResult& r) {
  const OptimizerResult& o = r.optimizer;
  std::fprintf(stderr, "trace %s #%d: %s, initial violation %.3g, %d evaluations, cost %.6g%s\n",
               suite, index, o.message.c_str(), o.initial_violation, o.evaluations, o.cost,
               r.used_search_guess ? " (search path flown)" : "");
  for (const OptimizerTraceLine& l : o.trace) {
    std::fprintf(stderr, "  round %d outer %2d  evals %5d  cost %.6g  max_violation %.3g", l.round,
                 l.outer, l.evaluations, l.cost, l.max_violation);
    if (l.rho > 0)
      std::fprintf(stderr, "  rho %.3g  max_mu %.3g  inner %d", l.rho, l.max_multiplier, l.inner_code);
    std::fprintf(stderr, "\n");
  }
}

// The converged reference (reference.hpp): how it is computed and where it is read.
struct RefOptions {
  std::string make_path;  // --make-reference: compute and merge into this file
  std::string read_path;  // --reference: report ratios to this file
  std::vector<OptimizerKind> backends = {OptimizerKind::kAlternating,
                                         OptimizerKind::kAlternatingAuglagMma};
  double budget_ms = 2000;
  double search_ms = 30;
};

// The options of a long run: the backend, its evaluation caps lifted.
PlannerOptions longRun(PlannerOptions o, OptimizerKind kind) {
  o.optimizer.kind = kind;
  o.optimizer.alternating_rounds = 1000;
  o.optimizer.alternating_evaluations = 10000;
  o.optimizer.max_evaluations = 1000000;
  o.optimizer.local_max_evaluations = 1000;
  return o;
}

// The best cost of the long runs of every backend from the request's search start; NaN and ""
// when none is accepted.
template <class Accept>
std::pair<double, std::string> bestLongRun(PlanRequest req, const PlannerOptions& base,
                                           const RefOptions& rf, Accept accept) {
  req.search_budget_s = rf.search_ms * 1e-3;  // the runs' own: the same search start
  req.optimizer_budget_s = rf.budget_ms * 1e-3;
  double best = std::numeric_limits<double>::quiet_NaN();
  std::string by;
  for (OptimizerKind k : rf.backends) {
    const PlannerOptions o = longRun(base, k);
    Planner planner(o);
    const PlanResult r = planner.plan(req);
    if (r.status != PlanStatus::kSuccess || !accept(r, o)) continue;
    if (!(r.cost >= best)) {  // also when best is NaN
      best = r.cost;
      by = toString(k);
    }
  }
  return {best, by};
}

std::string referenceSettings(const RefOptions& rf) {
  std::string names;
  for (OptimizerKind k : rf.backends) names += (names.empty() ? "" : ",") + std::string(toString(k));
  std::ostringstream s;
  s << "backends " << names << "; search budget " << rf.search_ms << " ms, optimizer budget "
    << rf.budget_ms << " ms; caps: 1000 rounds, 10000 SLSQP evaluations per round, 1e6 "
    << "evaluations, 1000 per AUGLAG subproblem";
  return s.str();
}

// One line of the ratio table.
struct RatioRow {
  std::string label, optimizer;
  std::vector<double> ratios;
};

void printRatios(const std::string& path, const std::vector<RatioRow>& rows, json* js) {
  std::printf("\ncost / converged reference (%s); a failure counts as +inf\n", path.c_str());
  std::printf("%-28s %-14s %6s %9s %9s %9s %8s\n", "problems", "optimizer", "N_ref", "ratio_med",
              "ratio_p95", "ratio_min", "failures");
  for (const RatioRow& r : rows) {
    const bench::RatioSummary s = bench::summarizeRatios(r.ratios);
    std::printf("%-28s %-14s %6d %9.4f %9.4f %9.4f %8d\n", r.label.c_str(), r.optimizer.c_str(),
                s.referenced, s.median, s.p95, s.below, s.failures);
    if (js != nullptr) {
      auto num = [](double x) -> json { return std::isfinite(x) ? json(x) : json(nullptr); };
      js->push_back({{"problems", r.label},
                     {"optimizer", r.optimizer},
                     {"referenced", s.referenced},
                     {"failures", s.failures},
                     {"ratio_median", num(s.median)},
                     {"ratio_p95", num(s.p95)},
                     {"ratio_min", num(s.below)}});
    }
  }
  std::fflush(stdout);
}

// --problems-from DIR: every *.json of the folder (paths, sorted), each read and its options
// checked, all before any is run; false (and a message) when the folder cannot be listed, has
// none, or one fails.
bool readDumpFolder(const std::string& dir, std::vector<std::string>* paths,
                    std::vector<io::PlanDump>* dumps) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    std::cerr << "mader-bench: --problems-from: '" << dir << "' is not a directory\n";
    return false;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".json") paths->push_back(e.path().string());
  }
  if (ec) {
    std::cerr << "mader-bench: --problems-from: cannot list '" << dir << "': " << ec.message() << "\n";
    return false;
  }
  std::sort(paths->begin(), paths->end());
  if (paths->empty()) {
    std::cerr << "mader-bench: --problems-from: no .json files in '" << dir << "'\n";
    return false;
  }
  for (const std::string& f : *paths) {
    try {
      dumps->push_back(io::loadPlanDump(f));
    } catch (const io::PlanJsonError& e) {
      std::cerr << "mader-bench: " << e.what() << "\n";
      return false;
    }
    if (const std::string e = dumps->back().options.validate(); !e.empty()) {
      std::cerr << "mader-bench: " << f << ": options: " << e << "\n";
      return false;
    }
  }
  return true;
}

struct ReplayOptions {
  std::string dir;
  bool dumped_budgets = false;  // the budgets in the files, not the command line's
  double budget_scale = 1.0;
  double search_ms = 30, opt_ms = 50;
  bool verbose = false;
  std::string json_path;
};

// The setter of a --...-optimizers list: names parsed into `out` (replacing it).
std::function<std::string(const std::vector<std::string>&)> optimizerList(std::vector<OptimizerKind>* out) {
  return [out](const std::vector<std::string>& items) -> std::string {
    out->clear();
    for (const std::string& s : items) {
      OptimizerKind k;
      if (!parseOptimizer(s, &k)) return "unknown optimizer '" + s + "'";
      out->push_back(k);
    }
    return {};
  };
}

// A dump's request with the run's budgets: the command line's or the dumped ones, scaled.
PlanRequest dumpRequest(const ReplayOptions& ro, const io::PlanDump& dump) {
  PlanRequest req = dump.request;
  if (!ro.dumped_budgets) {
    req.search_budget_s = ro.search_ms * 1e-3;
    req.optimizer_budget_s = ro.opt_ms * 1e-3;
  }
  req.search_budget_s *= ro.budget_scale;
  req.optimizer_budget_s *= ro.budget_scale;
  return req;
}

// The figures of one group of replayed dumps: its table row printed, its rejections (replayed
// and as dumped) appended, its JSON returned.
json replayGroup(const std::string& name, const std::vector<size_t>& idx,
                 const std::vector<io::PlanDump>& dumps, const std::vector<PlanResult>& results,
                 std::vector<SearchRejections>* replayed, std::vector<SearchRejections>* dumped) {
  std::vector<double> tot, srch, opt, cost;
  int ok = 0, same = 0;
  std::map<std::string, int> fails;
  SearchRejections rr, rd;
  for (size_t i : idx) {
    const PlanResult& r = results[i];
    tot.push_back(r.total_ms);
    srch.push_back(r.search_ms);
    opt.push_back(r.opt_ms);
    if (r.status == PlanStatus::kSuccess) {
      ++ok;
      cost.push_back(r.cost);
    } else {
      ++fails[toString(r.status)];
    }
    if (dumps[i].status == toString(r.status)) ++same;
    rr += r.search.rejections;
    rd += dumps[i].rejections;
  }
  const int n = static_cast<int>(idx.size());
  const Stats st = stats(tot), ss = stats(srch), so = stats(opt), sc = stats(cost);
  std::ostringstream fail;
  for (const auto& [k, v] : fails) fail << k << "=" << v << " ";
  std::printf("%-20s %5d %7.1f%% %5.1f%% | %8.2f %8.2f %8.2f | %8.2f %8.2f | %8.2f %8.2f | %9.3g  %s\n",
              name.c_str(), n, 100.0 * ok / n, 100.0 * same / n, st.median, st.p95, st.max,
              ss.median, ss.p95, so.median, so.p95, sc.median, fail.str().c_str());
  replayed->push_back(rr);
  dumped->push_back(rd);
  json rj = json::object(), dj = json::object();
  for (size_t k = 0; k < static_cast<size_t>(Rejection::kCount); ++k) {
    rj[toString(static_cast<Rejection>(k))] = rr.n[k];
    dj[toString(static_cast<Rejection>(k))] = rd.n[k];
  }
  return {{"dumped_outcome", name},
          {"problems", n},
          {"success_rate", static_cast<double>(ok) / n},
          {"same_status_rate", static_cast<double>(same) / n},
          {"total_ms", toJson(st)},
          {"search_ms", toJson(ss)},
          {"opt_ms", toJson(so)},
          {"cost", {{"median", sc.median}}},
          {"failures", fails},
          {"rejections_replayed", rj},
          {"rejections_dumped", dj}};
}

// --problems-from: the dumps replayed, grouped by their dumped outcome.
int replay(const ReplayOptions& ro) {
  std::vector<std::string> files;
  std::vector<io::PlanDump> dumps;
  if (!readDumpFolder(ro.dir, &files, &dumps)) return 2;
  // Groups by the outcome recorded in the run, then all together.
  std::map<std::string, std::vector<size_t>> groups;
  for (size_t i = 0; i < dumps.size(); ++i) groups[dumps[i].outcome].push_back(i);
  std::vector<std::pair<std::string, std::vector<size_t>>> rows(groups.begin(), groups.end());
  if (rows.size() > 1) {
    std::vector<size_t> all(dumps.size());
    for (size_t i = 0; i < all.size(); ++i) all[i] = i;
    rows.emplace_back("all", all);
  }
  std::printf("%zu problems from %s, budgets: %s x %g\n", dumps.size(), ro.dir.c_str(),
              ro.dumped_budgets ? "as dumped" : "command line", ro.budget_scale);
  std::printf("%-20s %5s %8s %6s | %8s %8s %8s | %8s %8s | %8s %8s | %9s  %s\n", "dumped_outcome", "N",
              "success", "same", "tot_med", "tot_p95", "tot_max", "srch_med", "srch_p95", "opt_med",
              "opt_p95", "cost_med", "replayed failures");
  std::vector<PlanResult> results(dumps.size());
  for (size_t i = 0; i < dumps.size(); ++i) {
    Planner planner(dumps[i].options);
    results[i] = planner.plan(dumpRequest(ro, dumps[i]));
    if (ro.verbose) {
      std::fprintf(stderr, "  %s: dumped %s (%s), replayed %s: %s\n", files[i].c_str(),
                   dumps[i].outcome.c_str(), dumps[i].status.c_str(), toString(results[i].status),
                   results[i].message.c_str());
    }
  }
  json js = {{"problems_from", ro.dir},
             {"dumped_budgets", ro.dumped_budgets},
             {"budget_scale", ro.budget_scale},
             {"groups", json::array()}};
  std::vector<std::string> labels;
  std::vector<SearchRejections> replayed, dumped;
  for (const auto& [name, idx] : rows) {
    labels.push_back(name);
    js["groups"].push_back(replayGroup(name, idx, dumps, results, &replayed, &dumped));
  }
  std::fflush(stdout);
  std::printf("\nreplayed:");
  printRejections(labels, replayed);
  std::printf("\nas dumped by the agents:");
  printRejections(labels, dumped);
  return writeJson(ro.json_path, js);
}

// The dumps of a folder, keyed for the reference (files by their names, the folder's key).
struct DumpFolder {
  std::vector<std::string> files;
  std::vector<io::PlanDump> dumps;
  std::string name, key;
};

bool readDumpsForReference(const std::string& dir, DumpFolder* d) {
  namespace fs = std::filesystem;
  if (!readDumpFolder(dir, &d->files, &d->dumps)) return false;
  for (std::string& f : d->files) f = fs::path(f).filename().string();  // the reference's keys
  fs::path folder = fs::path(dir).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();  // "DIR/"
  d->name = folder.filename().string();
  d->key = bench::dumpsKey(d->name);
  return true;
}

// --problems-from with --make-reference: the long runs of every dump, merged into the file.
int makeDumpsReference(const DumpFolder& d, const RefOptions& rf, bench::Reference* reference) {
  bench::ReferenceEntry entry;
  std::map<std::string, int> by;
  for (size_t i = 0; i < d.dumps.size(); ++i) {
    const auto [cost, who] = bestLongRun(d.dumps[i].request, d.dumps[i].options, rf,
                                         [](const PlanResult&, const PlannerOptions&) { return true; });
    entry.cost.push_back(cost);
    entry.by.push_back(who);
    entry.files.push_back(d.files[i]);
    ++by[who.empty() ? "none" : who];
  }
  reference->settings["dumps " + d.name] = referenceSettings(rf);
  bench::mergeReference(d.key, entry, reference);
  if (const std::string e = bench::saveReference(rf.make_path, *reference); !e.empty()) {
    std::cerr << "mader-bench: " << e << "\n";
    return 1;
  }
  std::printf("reference %s: %zu dumps, best by", d.key.c_str(), d.dumps.size());
  for (const auto& [k, v] : by) std::printf(" %s %d", k.c_str(), v);
  std::printf("\n");
  return 0;
}

// The dumps planned with the optimizer `kind` (as dumped without one): the table row printed,
// the cost ratios to ref_of (the reference's cost per file) returned.
RatioRow dumpsRatioRow(const DumpFolder& d, const ReplayOptions& ro,
                       const std::optional<OptimizerKind>& kind,
                       const std::map<std::string, double>& ref_of) {
  RatioRow row{d.key, kind ? toString(*kind) : "as dumped", {}};
  std::vector<double> tot, opt, cost;
  std::map<std::string, int> fails;
  int ok = 0;
  for (size_t i = 0; i < d.dumps.size(); ++i) {
    PlannerOptions o = d.dumps[i].options;
    if (kind) o.optimizer.kind = *kind;
    Planner planner(o);
    const PlanResult r = planner.plan(dumpRequest(ro, d.dumps[i]));
    tot.push_back(r.total_ms);
    opt.push_back(r.opt_ms);
    const bool success = r.status == PlanStatus::kSuccess;
    if (success) {
      ++ok;
      cost.push_back(r.cost);
    } else {
      ++fails[toString(r.status)];
    }
    const auto ri = ref_of.find(d.files[i]);
    row.ratios.push_back(bench::costRatio(success, r.cost, ri == ref_of.end()
                                                               ? std::numeric_limits<double>::quiet_NaN()
                                                               : ri->second));
  }
  const Stats st = stats(tot), so = stats(opt), sc = stats(cost);
  std::ostringstream fail;
  for (const auto& [k, v] : fails) fail << k << "=" << v << " ";
  std::printf("%-14s %5zu %7.1f%% | %8.2f %8.2f | %8.2f %8.2f | %9.3g  %s\n", row.optimizer.c_str(),
              d.dumps.size(), 100.0 * ok / d.dumps.size(), st.median, st.p95, so.median, so.p95,
              sc.median, fail.str().c_str());
  return row;
}

// --problems-from with --make-reference or --reference: the dumps as one more suite. Each dump
// is planned with its own options (the optimizer replaced by each of `kinds`, or as dumped when
// empty) and the command line's budgets; a success is the planner's own (a dump holds no true
// motion of the others for a dense check).
int dumpsAgainstReference(const ReplayOptions& ro, const RefOptions& rf,
                          const std::vector<OptimizerKind>& kinds, bench::Reference* reference,
                          const std::string& json_path) {
  DumpFolder d;
  if (!readDumpsForReference(ro.dir, &d)) return 2;
  if (!rf.make_path.empty()) return makeDumpsReference(d, rf, reference);
  const auto it = reference->entries.find(d.key);
  if (it == reference->entries.end()) {
    std::cerr << "mader-bench: --reference: no entry " << d.key << " in " << rf.read_path << "\n";
    return 2;
  }
  std::map<std::string, double> ref_of;
  for (size_t i = 0; i < it->second.files.size(); ++i) ref_of[it->second.files[i]] = it->second.cost[i];
  std::vector<RatioRow> rows;
  std::printf("%zu dumps from %s, budgets: %s\n", d.dumps.size(), ro.dir.c_str(),
              ro.dumped_budgets ? "as dumped" : "command line");
  std::printf("%-14s %5s %8s | %8s %8s | %8s %8s | %9s  %s\n", "optimizer", "N", "success", "tot_med",
              "tot_p95", "opt_med", "opt_p95", "cost_med", "failures");
  const std::vector<std::optional<OptimizerKind>> runs =
      kinds.empty() ? std::vector<std::optional<OptimizerKind>>{std::nullopt}
                    : std::vector<std::optional<OptimizerKind>>(kinds.begin(), kinds.end());
  for (const std::optional<OptimizerKind>& kind : runs) rows.push_back(dumpsRatioRow(d, ro, kind, ref_of));
  json js = {{"problems_from", ro.dir}, {"reference", rf.read_path}, {"ratios", json::array()}};
  printRatios(rf.read_path, rows, &js["ratios"]);
  return writeJson(json_path, js);
}

// Everything on the command line.
struct BenchOptions {
  std::vector<bench::Suite> suites = bench::allSuites();
  std::vector<Basis> bases = {Basis::kMinvo, Basis::kBernstein, Basis::kBSpline};
  std::vector<OptimizerKind> optimizers = {OptimizerKind::kAlternating, OptimizerKind::kAuglagMma};
  bool optimizers_given = false;  // --optimizers was on the command line
  int problems = 100;
  unsigned seed = 1;
  double search_ms = 30, opt_ms = 50;
  int num_pol = PlannerOptions().num_pol;
  double alloc_factor = PlannerOptions().alloc_factor;
  double terminal_hold = PlannerOptions().terminal_hold_s;
  std::string json_path;
  bool verbose = false;
  int trace = 0;
  ReplayOptions ro;
  RefOptions rf;
};

// The options of the suites' runs.
void addRunOptions(CLI::App& app, BenchOptions* b) {
  cli::addNameList(
      app, "--suites",
      [b](const std::vector<std::string>& items) -> std::string {
        b->suites.clear();
        for (const std::string& s : items) {
          bench::Suite x;
          if (!bench::parseSuite(s, &x)) return "unknown suite '" + s + "'";
          b->suites.push_back(x);
        }
        return {};
      },
      "empty,static,dynamic,agents,mixed,crowd", "the problem suites");
  cli::addNameList(
      app, "--bases",
      [b](const std::vector<std::string>& items) -> std::string {
        b->bases.clear();
        for (const std::string& s : items) {
          Basis x;
          if (!parseBasis(s, &x)) return "unknown basis '" + s + "'";
          b->bases.push_back(x);
        }
        return {};
      },
      "minvo,bernstein,bspline", "the bases");
  cli::addNameList(
      app, "--optimizers",
      optimizerList(&b->optimizers),
      "alt-slsqp,auglag-mma", "the optimizers: " + optimizerNames());
  cli::addInteger(app, "--problems", &b->problems, "problems per suite, in [1, 100000]");
  cli::addInteger(app, "--seed", &b->seed, "the problems' seed");
  cli::addNumber(app, "--search-budget-ms", &b->search_ms, "the search's budget per problem, > 0");
  cli::addNumber(app, "--opt-budget-ms", &b->opt_ms, "the optimizer's budget per problem, > 0");
  cli::addInteger(app, "--num-pol", &b->num_pol, "intervals of the trajectory");
  cli::addNumber(app, "--alloc-factor", &b->alloc_factor, "time allocation factor");
  cli::addNumber(app, "--terminal-hold", &b->terminal_hold, "s of terminal hold (the agent uses 1.5)");
  app.add_option("--json", b->json_path, "write the figures to FILE as JSON")->type_name("FILE");
  app.add_flag("--verbose", b->verbose, "print every failure to stderr");
  cli::addInteger(app, "--trace", &b->trace,
                  "print the optimizer's trace (per round and AUGLAG outer iteration) of the first "
                  "N problems of each configuration");
}

// The options of the reference and of the replay of dumps.
void addReferenceOptions(CLI::App& app, BenchOptions* b) {
  RefOptions& rf = b->rf;
  ReplayOptions& ro = b->ro;
  app.add_option("--make-reference", rf.make_path,
                 "compute the converged reference of these problems (the best cost of long runs of "
                 "--reference-optimizers) and merge it into FILE, instead of the runs")
      ->type_name("FILE");
  app.add_option("--reference", rf.read_path,
                 "after the runs, print each configuration's cost as a ratio to the reference in FILE")
      ->type_name("FILE");
  cli::addNameList(
      app, "--reference-optimizers",
      optimizerList(&rf.backends),
      "alt-slsqp,alt-auglag-mma", "--make-reference: the backends of the long runs");
  cli::addNumber(app, "--reference-budget-ms", &rf.budget_ms,
                 "--make-reference: the optimizer's budget of a long run, >= 2000");
  app.add_option("--problems-from", ro.dir,
                 "replay the planning requests dumped in DIR (mader-agent --dump-failures) instead "
                 "of the suites; the options are the dumped ones")
      ->type_name("DIR");
  app.add_flag("--dumped-budgets", ro.dumped_budgets,
               "--problems-from: the budgets of the dumps, not --search-budget-ms / --opt-budget-ms");
  cli::addNumber(app, "--budget-scale", &ro.budget_scale,
                 "--problems-from: multiply the budgets by this, > 0");
}

// The checks after parsing: -1 when the options go together, else the exit status (2).
int checkOptions(const CLI::App& app, const BenchOptions& b) {
  if (b.problems < 1 || b.problems > 100000)
    return cli::usageError(app, "--problems must be in [1, 100000]");
  if (!(b.search_ms > 0) || !(b.opt_ms > 0)) return cli::usageError(app, "budgets must be > 0");
  if (!(b.ro.budget_scale > 0) || !std::isfinite(b.ro.budget_scale))
    return cli::usageError(app, "--budget-scale must be > 0");
  if (b.ro.dir.empty() && (b.ro.dumped_budgets || b.ro.budget_scale != 1.0))
    return cli::usageError(app, "--dumped-budgets and --budget-scale need --problems-from");
  if (!b.rf.make_path.empty() && !b.rf.read_path.empty())
    return cli::usageError(app, "--make-reference and --reference are separate runs");
  if (!(b.rf.budget_ms >= 2000) || !std::isfinite(b.rf.budget_ms))
    return cli::usageError(app, "--reference-budget-ms must be >= 2000");
  return -1;
}

// The reference to compare with (--reference), or to merge into (--make-reference, when the
// file exists); false (and a message) when it cannot be read.
bool loadReferences(const RefOptions& rf, bench::Reference* reference) {
  if (!rf.read_path.empty()) {
    if (const std::string e = bench::loadReference(rf.read_path, reference); !e.empty()) {
      std::cerr << "mader-bench: --reference: " << e << "\n";
      return false;
    }
  }
  if (!rf.make_path.empty()) {
    std::error_code ec;
    if (std::filesystem::exists(rf.make_path, ec)) {
      if (const std::string e = bench::loadReference(rf.make_path, reference); !e.empty()) {
        std::cerr << "mader-bench: --make-reference: " << e << "\n";
        return false;
      }
    }
  }
  return true;
}

// --problems-from: the dumps replayed, or against the reference.
int dumpsMode(BenchOptions b, bench::Reference* reference) {
  b.ro.search_ms = b.search_ms;
  b.ro.opt_ms = b.opt_ms;
  b.ro.verbose = b.verbose;
  b.ro.json_path = b.json_path;
  if (b.rf.make_path.empty() && b.rf.read_path.empty()) return replay(b.ro);
  std::vector<OptimizerKind> kinds;
  if (b.optimizers_given) kinds = b.optimizers;
  return dumpsAgainstReference(b.ro, b.rf, kinds, reference, b.json_path);
}

// The planner options of a suite's configuration: the command line's, with `basis`.
PlannerOptions suiteOptions(const BenchOptions& b, Basis basis) {
  PlannerOptions o;
  o.basis = basis;
  o.num_pol = b.num_pol;
  o.alloc_factor = b.alloc_factor;
  o.terminal_hold_s = b.terminal_hold;
  return o;
}

// --make-reference without --problems-from: the long runs of every suite's problems, per
// basis, merged into the file.
int makeSuitesReference(const BenchOptions& b, bench::Reference* reference) {
  const RefOptions& rf = b.rf;
  reference->settings["suites " + std::to_string(b.problems) + " problems"] = referenceSettings(rf);
  for (bench::Suite suite : b.suites) {
    for (Basis basis : b.bases) {
      const PlannerOptions o = suiteOptions(b, basis);
      if (std::string e = o.validate(); !e.empty()) {
        std::cerr << "mader-bench: " << e << "\n";
        return 2;
      }
      const std::string key = bench::suiteKey(bench::toString(suite), toString(basis), b.terminal_hold, b.seed);
      bench::ReferenceEntry entry;
      std::map<std::string, int> by;
      for (int i = 0; i < b.problems; ++i) {
        const bench::Problem pb = bench::makeProblem(suite, b.seed, i, o);
        const auto [cost, who] = bestLongRun(pb.request, o, rf, [&](const PlanResult& r, const PlannerOptions& lo) {
          return bench::checkPlan(pb, r, lo).ok;
        });
        entry.cost.push_back(cost);
        entry.by.push_back(who);
        ++by[who.empty() ? "none" : who];
      }
      bench::mergeReference(key, entry, reference);
      if (const std::string e = bench::saveReference(rf.make_path, *reference); !e.empty()) {
        std::cerr << "mader-bench: " << e << "\n";
        return 1;
      }
      std::printf("reference %s: %d problems, best by", key.c_str(), b.problems);
      for (const auto& [k, v] : by) std::printf(" %s %d", k.c_str(), v);
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  return 0;
}

// What the problems of one configuration gave.
struct ConfigRun {
  std::vector<double> tot, srch, opt, cost;
  int ok = 0;
  std::vector<int> reasons = std::vector<int>(6, 0);  // statuses + check failures
  SearchRejections rej;
};

// Problem i of `suite` planned and checked into *run; its cost ratio to the reference (when
// there is one) appended to *row.
void runProblem(const BenchOptions& b, bench::Suite suite, int i, const PlannerOptions& o,
                Planner* planner, const bench::ReferenceEntry* ref, ConfigRun* run, RatioRow* row) {
  bench::Problem pb = bench::makeProblem(suite, b.seed, i, o);
  pb.request.search_budget_s = b.search_ms * 1e-3;
  pb.request.optimizer_budget_s = b.opt_ms * 1e-3;
  const PlanResult r = planner->plan(pb.request);
  if (i < b.trace) printTrace(bench::toString(suite), i, r);
  run->rej += r.search.rejections;
  run->tot.push_back(r.total_ms);
  run->srch.push_back(r.search_ms);
  run->opt.push_back(r.opt_ms);
  bool flown = false;
  if (r.status == PlanStatus::kSuccess) {
    const bench::CheckResult c = bench::checkPlan(pb, r, o);
    if (c.ok) {
      ++run->ok;
      run->cost.push_back(r.cost);
      flown = true;
    } else {
      ++run->reasons[5];
      if (b.verbose) std::fprintf(stderr, "  %s #%d check failed: %s\n", bench::toString(suite), i, c.why.c_str());
    }
  } else {
    ++run->reasons[static_cast<int>(r.status)];
    if (b.verbose) std::fprintf(stderr, "  %s #%d %s: %s\n", bench::toString(suite), i, toString(r.status), r.message.c_str());
  }
  if (ref != nullptr) {
    const std::vector<double>& rc = ref->cost;
    row->ratios.push_back(bench::costRatio(
        flown, r.cost, i < static_cast<int>(rc.size()) ? rc[i] : std::numeric_limits<double>::quiet_NaN()));
    if (b.verbose && row->ratios.back() < 1.0 - 1e-3)
      std::fprintf(stderr, "  %s #%d %s: cost %.6g, below the reference %.6g (%s)\n",
                   bench::toString(suite), i, row->optimizer.c_str(), r.cost, rc[i],
                   ref->by[i].c_str());
  }
}

// The table row of one configuration, printed; its JSON returned.
json printConfigRun(const BenchOptions& b, bench::Suite suite, Basis basis, OptimizerKind kind,
                    const ConfigRun& run) {
  const Stats st = stats(run.tot), ss = stats(run.srch), so = stats(run.opt), sc = stats(run.cost);
  std::ostringstream fail;
  const char* names[6] = {"", "invalid", "search", "infeasible", "deadline", "check"};
  for (int k = 1; k < 6; ++k)
    if (run.reasons[k]) fail << names[k] << "=" << run.reasons[k] << " ";
  std::printf("%-8s %-10s %-14s %5d %7.1f%% | %8.2f %8.2f %8.2f | %8.2f %8.2f | %8.2f %8.2f | %9.3g  %s\n",
              bench::toString(suite), toString(basis), toString(kind), b.problems,
              100.0 * run.ok / b.problems, st.median, st.p95, st.max, ss.median, ss.p95,
              so.median, so.p95, sc.median, fail.str().c_str());
  std::fflush(stdout);
  return {{"name", bench::toString(suite)},
          {"basis", toString(basis)},
          {"optimizer", toString(kind)},
          {"problems", b.problems},
          {"success_rate", static_cast<double>(run.ok) / b.problems},
          {"total_ms", toJson(st)},
          {"search_ms", toJson(ss)},
          {"opt_ms", toJson(so)},
          {"cost", {{"median", sc.median}}},
          {"failures",
           {{"search", run.reasons[2]},
            {"infeasible", run.reasons[3]},
            {"deadline", run.reasons[4]},
            {"check", run.reasons[5]}}}};
}

// The suites' runs: every suite, basis and optimizer; with --reference, the cost ratios.
int runSuites(const BenchOptions& b, const bench::Reference& reference) {
  std::vector<RatioRow> ratio_rows;
  // Keys in the order they were always written.
  json js = {{"problems_per_suite", b.problems},   {"seed", b.seed},
             {"search_budget_ms", b.search_ms},    {"opt_budget_ms", b.opt_ms},
             {"terminal_hold_s", b.terminal_hold}, {"suites", json::array()}};
  std::printf("%-8s %-10s %-14s %5s %8s | %8s %8s %8s | %8s %8s | %8s %8s | %9s  %s\n", "suite",
              "basis", "optimizer", "N", "success", "tot_med", "tot_p95", "tot_max", "srch_med",
              "srch_p95", "opt_med", "opt_p95", "cost_med", "failures");
  std::vector<std::string> labels;
  std::vector<SearchRejections> rejections;
  for (bench::Suite suite : b.suites) {
    for (Basis basis : b.bases) {
      for (OptimizerKind kind : b.optimizers) {
        PlannerOptions o = suiteOptions(b, basis);
        o.optimizer.kind = kind;
        o.optimizer.trace = b.trace > 0;
        if (std::string e = o.validate(); !e.empty()) {
          std::cerr << "mader-bench: " << e << "\n";
          return 2;
        }
        Planner planner(o);
        ConfigRun run;
        const std::string key = bench::suiteKey(bench::toString(suite), toString(basis), b.terminal_hold, b.seed);
        const auto ref_it = reference.entries.find(key);
        const bench::ReferenceEntry* ref = ref_it != reference.entries.end() ? &ref_it->second : nullptr;
        RatioRow ratio_row{key, toString(kind), {}};
        for (int i = 0; i < b.problems; ++i) runProblem(b, suite, i, o, &planner, ref, &run, &ratio_row);
        if (ref != nullptr) {
          ratio_rows.push_back(ratio_row);
        } else if (!b.rf.read_path.empty()) {
          std::fprintf(stderr, "mader-bench: --reference: no entry %s in %s\n", key.c_str(),
                       b.rf.read_path.c_str());
        }
        js["suites"].push_back(printConfigRun(b, suite, basis, kind, run));
        labels.push_back(std::string(bench::toString(suite)) + "/" + toString(basis) + "/" + toString(kind));
        rejections.push_back(run.rej);
      }
    }
  }
  printRejections(labels, rejections);
  if (!b.rf.read_path.empty()) {
    js["reference"] = b.rf.read_path;
    js["ratios"] = json::array();
    printRatios(b.rf.read_path, ratio_rows, &js["ratios"]);
  }
  return writeJson(b.json_path, js);
}

}  // namespace

int main(int argc, char** argv) {
  BenchOptions b;
  CLI::App app{
      "Fixed-seed suites of single-iteration planning problems, run for each basis and\n"
      "optimizer configuration.",
      "mader-bench"};
  addRunOptions(app, &b);
  addReferenceOptions(app, &b);
  if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
  if (const int rc = checkOptions(app, b); rc >= 0) return rc;
  b.optimizers_given = app.count("--optimizers") > 0;
  bench::Reference reference;
  if (!loadReferences(b.rf, &reference)) return 2;
  b.rf.search_ms = b.search_ms;
  // Three modes: the dumps of a folder, the reference of the suites, or the suites' runs.
  if (!b.ro.dir.empty()) return dumpsMode(b, &reference);
  if (!b.rf.make_path.empty()) return makeSuitesReference(b, &reference);
  return runSuites(b, reference);
}
