// mader-bench: fixed-seed suites of single-iteration planning problems, run for each basis
// and optimizer configuration. A problem counts as a success only when the planner reports
// success AND the independent dense check of problems.hpp passes.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "mader/statistics.hpp"
#include "problems.hpp"

using namespace mader;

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

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

void usage() {
  std::cerr << "usage: mader-bench [--suites empty,static,dynamic,agents,mixed]\n"
               "                   [--bases minvo,bernstein,bspline]\n"
               "                   [--optimizers alt-slsqp,auglag-mma,mma,slsqp] [--problems N] [--seed S]\n"
               "                   [--search-budget-ms X] [--opt-budget-ms Y] [--num-pol K]\n"
               "                   [--alloc-factor F] [--terminal-hold S (default 0; the agent uses 1.5)]\n"
               "                   [--json FILE] [--verbose]\n";
}

std::string json(const Stats& s) {
  std::ostringstream os;
  os << "{\"median\":" << s.median << ",\"p95\":" << s.p95 << ",\"max\":" << s.max << "}";
  return os.str();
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
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument("missing value after " + a);
        return argv[++i];
      };
      if (a == "--suites") {
        suites.clear();
        for (const std::string& s : split(next())) {
          bench::Suite x;
          if (!bench::parseSuite(s, &x)) throw std::invalid_argument("unknown suite " + s);
          suites.push_back(x);
        }
      } else if (a == "--bases") {
        bases.clear();
        for (const std::string& s : split(next())) {
          Basis b;
          if (!parseBasis(s, &b)) throw std::invalid_argument("unknown basis " + s);
          bases.push_back(b);
        }
      } else if (a == "--optimizers") {
        optimizers.clear();
        for (const std::string& s : split(next())) {
          OptimizerKind k;
          if (!parseOptimizer(s, &k)) throw std::invalid_argument("unknown optimizer " + s);
          optimizers.push_back(k);
        }
      } else if (a == "--problems") {
        problems = std::stoi(next());
        if (problems < 1 || problems > 100000) throw std::invalid_argument("--problems 1..100000");
      } else if (a == "--seed") {
        seed = static_cast<unsigned>(std::stoul(next()));
      } else if (a == "--search-budget-ms") {
        search_ms = std::stod(next());
      } else if (a == "--opt-budget-ms") {
        opt_ms = std::stod(next());
      } else if (a == "--alloc-factor") {
        alloc_factor = std::stod(next());
      } else if (a == "--terminal-hold") {
        terminal_hold = std::stod(next());
      } else if (a == "--num-pol") {
        num_pol = std::stoi(next());
      } else if (a == "--json") {
        json_path = next();
      } else if (a == "--verbose") {
        verbose = true;
      } else if (a == "--help" || a == "-h") {
        usage();
        return 0;
      } else {
        throw std::invalid_argument("unknown argument " + a);
      }
    }
    if (!(search_ms > 0) || !(opt_ms > 0)) throw std::invalid_argument("budgets must be > 0");
  } catch (const std::exception& e) {
    std::cerr << "mader-bench: " << e.what() << "\n";
    usage();
    return 2;
  }

  std::ostringstream js;
  js << "{\"problems_per_suite\":" << problems << ",\"seed\":" << seed
     << ",\"search_budget_ms\":" << search_ms << ",\"opt_budget_ms\":" << opt_ms
     << ",\"terminal_hold_s\":" << terminal_hold
     << ",\"suites\":[";
  bool first = true;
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
        js << (first ? "" : ",") << "{\"name\":\"" << bench::toString(suite) << "\",\"basis\":\""
           << toString(basis) << "\",\"optimizer\":\"" << toString(kind)
           << "\",\"problems\":" << problems << ",\"success_rate\":"
           << static_cast<double>(ok) / problems << ",\"total_ms\":" << json(st)
           << ",\"search_ms\":" << json(ss) << ",\"opt_ms\":" << json(so)
           << ",\"cost\":{\"median\":" << sc.median << "},\"failures\":{\"search\":" << reasons[2]
           << ",\"infeasible\":" << reasons[3] << ",\"deadline\":" << reasons[4]
           << ",\"check\":" << reasons[5] << "}}";
        first = false;
      }
    }
  }
  js << "]}\n";
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    if (!f) {
      std::cerr << "mader-bench: cannot write " << json_path << "\n";
      return 1;
    }
    f << js.str();
  }
  return 0;
}
