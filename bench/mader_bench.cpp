// mader-bench: fixed-seed suites of single-iteration planning problems, run for each basis
// and optimizer configuration. A problem counts as a success only when the planner reports
// success AND the independent dense check of problems.hpp passes.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "mader/statistics.hpp"
#include "mader_cli/cli.hpp"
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
      "alt-slsqp,auglag-mma", "the optimizers: alt-slsqp, auglag-mma, mma, slsqp");
  cli::addInteger(app, "--problems", &problems, "problems per suite, in [1, 100000]");
  cli::addInteger(app, "--seed", &seed, "the problems' seed");
  cli::addNumber(app, "--search-budget-ms", &search_ms, "the search's budget per problem, > 0");
  cli::addNumber(app, "--opt-budget-ms", &opt_ms, "the optimizer's budget per problem, > 0");
  cli::addInteger(app, "--num-pol", &num_pol, "intervals of the trajectory");
  cli::addNumber(app, "--alloc-factor", &alloc_factor, "time allocation factor");
  cli::addNumber(app, "--terminal-hold", &terminal_hold, "s of terminal hold (the agent uses 1.5)");
  app.add_option("--json", json_path, "write the figures to FILE as JSON")->type_name("FILE");
  app.add_flag("--verbose", verbose, "print every failure to stderr");
  if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
  if (problems < 1 || problems > 100000)
    return cli::usageError(app, "--problems must be in [1, 100000]");
  if (!(search_ms > 0) || !(opt_ms > 0)) return cli::usageError(app, "budgets must be > 0");

  // Keys in the order they were always written.
  json js = {{"problems_per_suite", problems},   {"seed", seed},
             {"search_budget_ms", search_ms},    {"opt_budget_ms", opt_ms},
             {"terminal_hold_s", terminal_hold}, {"suites", json::array()}};
  std::printf("%-8s %-10s %-11s %5s %8s | %8s %8s %8s | %8s %8s | %8s %8s | %9s  %s\n", "suite",
              "basis", "optimizer", "N", "success", "tot_med", "tot_p95", "tot_max", "srch_med",
              "srch_p95", "opt_med", "opt_p95", "cost_med", "failures");
  for (bench::Suite suite : suites) {
    for (Basis basis : bases) {
      for (OptimizerKind kind : optimizers) {
        PlannerOptions o;
        o.basis = basis;
        o.optimizer.kind = kind;
        o.num_pol = num_pol;
        o.alloc_factor = alloc_factor;
        o.terminal_hold_s = terminal_hold;
        if (std::string e = o.validate(); !e.empty()) {
          std::cerr << "mader-bench: " << e << "\n";
          return 2;
        }
        Planner planner(o);
        std::vector<double> tot, srch, opt, cost;
        int ok = 0;
        std::vector<int> reasons(6, 0);  // statuses + check failures
        for (int i = 0; i < problems; ++i) {
          bench::Problem pb = bench::makeProblem(suite, seed, i, o);
          pb.request.search_budget_s = search_ms * 1e-3;
          pb.request.optimizer_budget_s = opt_ms * 1e-3;
          const PlanResult r = planner.plan(pb.request);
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
        std::printf("%-8s %-10s %-11s %5d %7.1f%% | %8.2f %8.2f %8.2f | %8.2f %8.2f | %8.2f %8.2f | %9.3g  %s\n",
                    bench::toString(suite), toString(basis), toString(kind), problems,
                    100.0 * ok / problems, st.median, st.p95, st.max, ss.median, ss.p95,
                    so.median, so.p95, sc.median, fail.str().c_str());
        std::fflush(stdout);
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
