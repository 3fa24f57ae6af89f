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
#include <map>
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

bool i_trace(int n) { return n > 0; }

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

struct ReplayOptions {
  std::string dir;
  bool dumped_budgets = false;  // the budgets in the files, not the command line's
  double budget_scale = 1.0;
  double search_ms = 30, opt_ms = 50;
  bool verbose = false;
  std::string json_path;
};

// --problems-from: every *.json of the folder (sorted), all read before any is run.
int replay(const ReplayOptions& ro) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(ro.dir, ec)) {
    std::cerr << "mader-bench: --problems-from: '" << ro.dir << "' is not a directory\n";
    return 2;
  }
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(ro.dir, ec)) {
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  }
  if (ec) {
    std::cerr << "mader-bench: --problems-from: cannot list '" << ro.dir << "': " << ec.message() << "\n";
    return 2;
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::cerr << "mader-bench: --problems-from: no .json files in '" << ro.dir << "'\n";
    return 2;
  }
  std::vector<io::PlanDump> dumps;
  for (const std::string& f : files) {
    try {
      dumps.push_back(io::loadPlanDump(f));
    } catch (const io::PlanJsonError& e) {
      std::cerr << "mader-bench: " << e.what() << "\n";
      return 2;
    }
    if (const std::string e = dumps.back().options.validate(); !e.empty()) {
      std::cerr << "mader-bench: " << f << ": options: " << e << "\n";
      return 2;
    }
  }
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
    PlanRequest req = dumps[i].request;
    if (!ro.dumped_budgets) {
      req.search_budget_s = ro.search_ms * 1e-3;
      req.optimizer_budget_s = ro.opt_ms * 1e-3;
    }
    req.search_budget_s *= ro.budget_scale;
    req.optimizer_budget_s *= ro.budget_scale;
    Planner planner(dumps[i].options);
    results[i] = planner.plan(req);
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
    labels.push_back(name);
    replayed.push_back(rr);
    dumped.push_back(rd);
    json rj = json::object(), dj = json::object();
    for (size_t k = 0; k < static_cast<size_t>(Rejection::kCount); ++k) {
      rj[toString(static_cast<Rejection>(k))] = rr.n[k];
      dj[toString(static_cast<Rejection>(k))] = rd.n[k];
    }
    js["groups"].push_back({{"dumped_outcome", name},
                            {"problems", n},
                            {"success_rate", static_cast<double>(ok) / n},
                            {"same_status_rate", static_cast<double>(same) / n},
                            {"total_ms", toJson(st)},
                            {"search_ms", toJson(ss)},
                            {"opt_ms", toJson(so)},
                            {"cost", {{"median", sc.median}}},
                            {"failures", fails},
                            {"rejections_replayed", rj},
                            {"rejections_dumped", dj}});
  }
  std::fflush(stdout);
  std::printf("\nreplayed:");
  printRejections(labels, replayed);
  std::printf("\nas dumped by the agents:");
  printRejections(labels, dumped);
  if (!ro.json_path.empty()) {
    std::ofstream f(ro.json_path);
    if (!f) {
      std::cerr << "mader-bench: cannot write " << ro.json_path << "\n";
      return 1;
    }
    f << js.dump() << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<bench::Suite> suites = bench::allSuites();
  std::vector<Basis> bases = {Basis::kMinvo, Basis::kBernstein, Basis::kBSpline};
  std::vector<OptimizerKind> optimizers = {OptimizerKind::kAlternating, OptimizerKind::kAuglagMma};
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
  CLI::App app{
      "Fixed-seed suites of single-iteration planning problems, run for each basis and\n"
      "optimizer configuration.",
      "mader-bench"};
  cli::addNameList(
      app, "--suites",
      [&](const std::vector<std::string>& items) -> std::string {
        suites.clear();
        for (const std::string& s : items) {
          bench::Suite x;
          if (!bench::parseSuite(s, &x)) return "unknown suite '" + s + "'";
          suites.push_back(x);
        }
        return {};
      },
      "empty,static,dynamic,agents,mixed,crowd", "the problem suites");
  cli::addNameList(
      app, "--bases",
      [&](const std::vector<std::string>& items) -> std::string {
        bases.clear();
        for (const std::string& s : items) {
          Basis b;
          if (!parseBasis(s, &b)) return "unknown basis '" + s + "'";
          bases.push_back(b);
        }
        return {};
      },
      "minvo,bernstein,bspline", "the bases");
  cli::addNameList(
      app, "--optimizers",
      [&](const std::vector<std::string>& items) -> std::string {
        optimizers.clear();
        for (const std::string& s : items) {
          OptimizerKind k;
          if (!parseOptimizer(s, &k)) return "unknown optimizer '" + s + "'";
          optimizers.push_back(k);
        }
        return {};
      },
      "alt-slsqp,alt-auglag-mma", "the optimizers: " + optimizerNames());
  cli::addInteger(app, "--problems", &problems, "problems per suite, in [1, 100000]");
  cli::addInteger(app, "--seed", &seed, "the problems' seed");
  cli::addNumber(app, "--search-budget-ms", &search_ms, "the search's budget per problem, > 0");
  cli::addNumber(app, "--opt-budget-ms", &opt_ms, "the optimizer's budget per problem, > 0");
  cli::addInteger(app, "--num-pol", &num_pol, "intervals of the trajectory");
  cli::addNumber(app, "--alloc-factor", &alloc_factor, "time allocation factor");
  cli::addNumber(app, "--terminal-hold", &terminal_hold, "s of terminal hold (the agent uses 1.5)");
  app.add_option("--json", json_path, "write the figures to FILE as JSON")->type_name("FILE");
  app.add_flag("--verbose", verbose, "print every failure to stderr");
  cli::addInteger(app, "--trace", &trace,
                  "print the optimizer's trace (per round and AUGLAG outer iteration) of the first "
                  "N problems of each configuration");
  app.add_option("--problems-from", ro.dir,
                 "replay the planning requests dumped in DIR (mader-agent --dump-failures) instead "
                 "of the suites; the options are the dumped ones")
      ->type_name("DIR");
  app.add_flag("--dumped-budgets", ro.dumped_budgets,
               "--problems-from: the budgets of the dumps, not --search-budget-ms / --opt-budget-ms");
  cli::addNumber(app, "--budget-scale", &ro.budget_scale,
                 "--problems-from: multiply the budgets by this, > 0");
  if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
  if (problems < 1 || problems > 100000)
    return cli::usageError(app, "--problems must be in [1, 100000]");
  if (!(search_ms > 0) || !(opt_ms > 0)) return cli::usageError(app, "budgets must be > 0");
  if (!(ro.budget_scale > 0) || !std::isfinite(ro.budget_scale))
    return cli::usageError(app, "--budget-scale must be > 0");
  if (ro.dir.empty() && (ro.dumped_budgets || ro.budget_scale != 1.0))
    return cli::usageError(app, "--dumped-budgets and --budget-scale need --problems-from");
  if (!ro.dir.empty()) {
    ro.search_ms = search_ms;
    ro.opt_ms = opt_ms;
    ro.verbose = verbose;
    ro.json_path = json_path;
    return replay(ro);
  }

  // Keys in the order they were always written.
  json js = {{"problems_per_suite", problems},   {"seed", seed},
             {"search_budget_ms", search_ms},    {"opt_budget_ms", opt_ms},
             {"terminal_hold_s", terminal_hold}, {"suites", json::array()}};
  std::printf("%-8s %-10s %-14s %5s %8s | %8s %8s %8s | %8s %8s | %8s %8s | %9s  %s\n", "suite",
              "basis", "optimizer", "N", "success", "tot_med", "tot_p95", "tot_max", "srch_med",
              "srch_p95", "opt_med", "opt_p95", "cost_med", "failures");
  std::vector<std::string> labels;
  std::vector<SearchRejections> rejections;
  for (bench::Suite suite : suites) {
    for (Basis basis : bases) {
      for (OptimizerKind kind : optimizers) {
        PlannerOptions o;
        o.basis = basis;
        o.optimizer.kind = kind;
        o.num_pol = num_pol;
        o.alloc_factor = alloc_factor;
        o.terminal_hold_s = terminal_hold;
        o.optimizer.trace = i_trace(trace);
        if (std::string e = o.validate(); !e.empty()) {
          std::cerr << "mader-bench: " << e << "\n";
          return 2;
        }
        Planner planner(o);
        std::vector<double> tot, srch, opt, cost;
        int ok = 0;
        std::vector<int> reasons(6, 0);  // statuses + check failures
        SearchRejections rej;
        for (int i = 0; i < problems; ++i) {
          bench::Problem pb = bench::makeProblem(suite, seed, i, o);
          pb.request.search_budget_s = search_ms * 1e-3;
          pb.request.optimizer_budget_s = opt_ms * 1e-3;
          const PlanResult r = planner.plan(pb.request);
          if (i < trace) printTrace(bench::toString(suite), i, r);
          rej += r.search.rejections;
          tot.push_back(r.total_ms);
          srch.push_back(r.search_ms);
          opt.push_back(r.opt_ms);
          if (r.status == PlanStatus::kSuccess) {
            const bench::CheckResult c = bench::checkPlan(pb, r, o);
            if (c.ok) {
              ++ok;
              cost.push_back(r.cost);
            } else {
              ++reasons[5];
              if (verbose) std::fprintf(stderr, "  %s #%d check failed: %s\n", bench::toString(suite), i, c.why.c_str());
            }
          } else {
            ++reasons[static_cast<int>(r.status)];
            if (verbose) std::fprintf(stderr, "  %s #%d %s: %s\n", bench::toString(suite), i, toString(r.status), r.message.c_str());
          }
        }
        const Stats st = stats(tot), ss = stats(srch), so = stats(opt), sc = stats(cost);
        std::ostringstream fail;
        const char* names[6] = {"", "invalid", "search", "infeasible", "deadline", "check"};
        for (int k = 1; k < 6; ++k)
          if (reasons[k]) fail << names[k] << "=" << reasons[k] << " ";
        std::printf("%-8s %-10s %-14s %5d %7.1f%% | %8.2f %8.2f %8.2f | %8.2f %8.2f | %8.2f %8.2f | %9.3g  %s\n",
                    bench::toString(suite), toString(basis), toString(kind), problems,
                    100.0 * ok / problems, st.median, st.p95, st.max, ss.median, ss.p95,
                    so.median, so.p95, sc.median, fail.str().c_str());
        std::fflush(stdout);
        labels.push_back(std::string(bench::toString(suite)) + "/" + toString(basis) + "/" + toString(kind));
        rejections.push_back(rej);
        js["suites"].push_back({{"name", bench::toString(suite)},
                                {"basis", toString(basis)},
                                {"optimizer", toString(kind)},
                                {"problems", problems},
                                {"success_rate", static_cast<double>(ok) / problems},
                                {"total_ms", toJson(st)},
                                {"search_ms", toJson(ss)},
                                {"opt_ms", toJson(so)},
                                {"cost", {{"median", sc.median}}},
                                {"failures",
                                 {{"search", reasons[2]},
                                  {"infeasible", reasons[3]},
                                  {"deadline", reasons[4]},
                                  {"check", reasons[5]}}}});
      }
    }
  }
  printRejections(labels, rejections);
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    if (!f) {
      std::cerr << "mader-bench: cannot write " << json_path << "\n";
      return 1;
    }
    f << js.dump() << "\n";
  }
  return 0;
}
