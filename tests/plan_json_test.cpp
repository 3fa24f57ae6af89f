// Planning problems as JSON (mader_io/plan_json.hpp): a dump written and read back is the same
// problem bit for bit and plans to the same result; bad input (NaN, infinities, a truncated
// file, unknown or missing fields, wrong types) is refused with the path of what is wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "mader_io/plan_json.hpp"
#include "problems.hpp"

namespace mader {
namespace {

using json = nlohmann::json;

// Options with every field away from its default, so a field that is not written or not read
// shows up as a difference.
PlannerOptions unusualOptions() {
  PlannerOptions o;
  o.num_pol = 5;
  o.radius = 3.5;
  o.v_max = Vec3(2.1, 2.2, 2.3);
  o.a_max = Vec3(11, 12, 7.5);
  o.half_extent = Vec3(0.2, 0.21, 0.22);
  o.basis = Basis::kBernstein;
  o.gamma = 0.09;
  o.alloc_factor = 1.25;
  o.min_duration = 0.35;
  o.omega = 900;
  o.terminal_hold_s = 1.5;
  o.search.samples[0] = 4;
  o.search.samples[1] = 5;
  o.search.samples[2] = 3;
  o.search.bias = 1.1;
  o.search.voxel_fraction = 0.45;
  o.search.goal_tolerance = 0.4;
  o.search.stop_at_first_complete = false;
  o.search.min_progress = 0.3;
  o.search.max_nodes = 123456;
  o.search.limit_margin = 2e-4;
  o.optimizer.kind = OptimizerKind::kAuglagMma;
  o.optimizer.feasibility_tol = 2e-3;
  o.optimizer.limit_margin = 3e-3;
  o.optimizer.dual_ftol_rel = 1e-7;
  o.optimizer.dual_max_evaluations = 400;
  o.optimizer.xtol_rel = 1e-6;
  o.optimizer.ftol_rel = 1e-8;
  o.optimizer.max_evaluations = 1500;
  o.optimizer.local_max_evaluations = 40;
  o.optimizer.alternating_rounds = 5;
  o.optimizer.alternating_evaluations = 50;
  o.optimizer.alternating_keep = 0.07;
  o.verify_tol = 2e-2;
  o.fallback_radius_factor = 0.4;
  o.workspace_margin = 0.02;
  o.workspace_start_tolerance = 0.2;
  return o;
}

io::PlanDump mixedDump(int index, const PlannerOptions& o) {
  io::PlanDump d;
  d.agent = 3;
  d.iteration = 17;
  d.t = 12.345678901234567;
  d.outcome = "search_failed";
  d.status = "search_failed";
  d.message = "search: no control point passes the checks";
  d.search_ms = 1.0 / 3.0;
  d.rejections[Rejection::kSepObstacle] = 42;
  d.options = o;
  d.request = bench::makeProblem(bench::Suite::kMixed, 1, index, o).request;
  return d;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expectSameTrajectory(const PiecewisePolynomial& a, const PiecewisePolynomial& b) {
  ASSERT_EQ(a.times.size(), b.times.size());
  ASSERT_EQ(a.coeffs.size(), b.coeffs.size());
  for (size_t i = 0; i < a.times.size(); ++i) EXPECT_TRUE(sameBits(a.times[i], b.times[i]));
  for (size_t i = 0; i < a.coeffs.size(); ++i)
    for (int k = 0; k < 12; ++k)
      EXPECT_TRUE(sameBits(a.coeffs[i](k % 3, k / 3), b.coeffs[i](k % 3, k / 3))) << i << " " << k;
}

TEST(PlanJson, RoundTripIsExactAndEveryFieldIsWritten) {
  const io::PlanDump d = mixedDump(4, unusualOptions());
  const std::string text = io::writePlanDump(d);
  const io::PlanDump back = io::readPlanDump(text);
  // The same text again: nothing lost, nothing rounded.
  EXPECT_EQ(io::writePlanDump(back), text);
  // Every field of the options differs from the default, and every one survives.
  EXPECT_NE(io::toJson(back.options).dump(), io::toJson(PlannerOptions()).dump());
  const json opt = io::toJson(back.options), def = io::toJson(PlannerOptions());
  for (auto it = opt.begin(); it != opt.end(); ++it) {
    if (it.value().is_object()) {
      for (auto jt = it.value().begin(); jt != it.value().end(); ++jt)
        EXPECT_NE(jt.value(), def[it.key()][jt.key()]) << it.key() << "." << jt.key();
    } else {
      EXPECT_NE(it.value(), def[it.key()]) << it.key();
    }
  }
  EXPECT_EQ(back.agent, 3);
  EXPECT_EQ(back.iteration, 17u);
  EXPECT_TRUE(sameBits(back.t, d.t));
  EXPECT_TRUE(sameBits(back.search_ms, d.search_ms));
  EXPECT_EQ(back.rejections, d.rejections);
  ASSERT_EQ(back.request.others.size(), d.request.others.size());
  ASSERT_EQ(back.request.static_boxes.size(), d.request.static_boxes.size());
  // The workspace, its unbounded faces included (written as null).
  EXPECT_EQ(back.request.workspace.min, d.request.workspace.min);
  EXPECT_EQ(back.request.workspace.max, d.request.workspace.max);
  EXPECT_FALSE(std::isfinite(d.request.workspace.max.z()));
  for (size_t i = 0; i < d.request.others.size(); ++i) {
    EXPECT_EQ(back.request.others[i].kind, d.request.others[i].kind);
    EXPECT_EQ(back.request.others[i].id, d.request.others[i].id);
    EXPECT_EQ(back.request.others[i].half_extent, d.request.others[i].half_extent);
    expectSameTrajectory(back.request.others[i].trajectory, d.request.others[i].trajectory);
  }
}

TEST(PlanJson, ARequestReadBackPlansToTheSameResult) {
  // Budgets far beyond what these problems take, so time does not cut the search or the
  // optimizer; a fresh planner on each side (the LP object is reused across plans).
  int successes = 0;
  for (int i = 0; i < 6; ++i) {
    PlannerOptions o;
    o.terminal_hold_s = 1.5;
    io::PlanDump d = mixedDump(i, o);
    d.request.search_budget_s = 20.0;
    d.request.optimizer_budget_s = 20.0;
    const io::PlanDump back = io::readPlanDump(io::writePlanDump(d));
    const PlanResult a = Planner(d.options).plan(d.request);
    const PlanResult b = Planner(back.options).plan(back.request);
    ASSERT_EQ(a.status, b.status) << i;
    EXPECT_EQ(a.message, b.message);
    EXPECT_EQ(a.search.rejections, b.search.rejections);
    EXPECT_EQ(a.search.nodes_expanded, b.search.nodes_expanded);
    if (a.status == PlanStatus::kSuccess) {
      ++successes;
      expectSameTrajectory(a.trajectory, b.trajectory);
      EXPECT_TRUE(sameBits(a.cost, b.cost));
    }
  }
  EXPECT_GT(successes, 0);
}

// The text of a dump with `edit` applied to its JSON.
template <class F>
std::string edited(F edit) {
  json j = io::toJson(mixedDump(1, PlannerOptions()));
  edit(j);
  return j.dump();
}

void expectError(const std::string& text, const std::string& needle) {
  try {
    io::readPlanDump(text);
    ADD_FAILURE() << "accepted; expected an error with '" << needle << "'";
  } catch (const io::PlanJsonError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(PlanJson, NonFiniteNumbersAreRefusedWithTheirPath) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {nan, inf, -inf}) {
    io::PlanDump d = mixedDump(1, PlannerOptions());
    d.request.p.y() = bad;
    expectError(io::writePlanDump(d), "request.p[1]: not a finite number");
    d = mixedDump(1, PlannerOptions());
    d.request.others.at(0).trajectory.coeffs.at(0)(2, 1) = bad;
    expectError(io::writePlanDump(d), "request.others[0].trajectory.coeffs[0][2][1]");
    d = mixedDump(1, PlannerOptions());
    d.options.radius = bad;
    expectError(io::writePlanDump(d), "options.radius: not a finite number");
  }
  // Numbers too large for a double do not parse as JSON numbers.
  expectError(edited([](json& j) { j["t"] = "1e999"; }), "t: expected a number");
}

TEST(PlanJson, TruncatedAndMalformedTextIsRefused) {
  const std::string text = io::writePlanDump(mixedDump(1, PlannerOptions()));
  for (size_t cut : {size_t{0}, size_t{1}, text.size() / 3, text.size() / 2, text.size() - 3})
    expectError(text.substr(0, cut), "not valid JSON");
  expectError("[1, 2, 3]", "expected an object");
}

TEST(PlanJson, UnknownMissingAndMistypedFieldsAreRefused) {
  expectError(edited([](json& j) { j["request"]["bogus"] = json::object(); }),
              "request.bogus: unknown field");
  expectError(edited([](json& j) { j["request"]["workspace"].erase("min"); }),
              "request.workspace.min: missing");
  expectError(edited([](json& j) { j["request"]["workspace"]["note"] = 1; }),
              "request.workspace.note: unknown field");
  expectError(edited([](json& j) { j["request"]["workspace"]["min"][0] = "x"; }),
              "request.workspace.min[0]: expected a number, got string");
  expectError(edited([](json& j) { j["request"]["workspace"]["max"][2] = -5.0; }),
              "request.workspace: workspace");
  expectError(edited([](json& j) { j["options"]["search"].erase("max_nodes"); }),
              "options.search.max_nodes: missing");
  expectError(edited([](json& j) { j.erase("outcome"); }), "outcome: missing");
  expectError(edited([](json& j) { j["request"]["others"][0]["kind"] = "robot"; }),
              "request.others[0].kind: expected one of \"agent\", \"dynamic_obstacle\", got \"robot\"");
  expectError(edited([](json& j) { j["options"]["basis"] = 3; }), "options.basis");
  expectError(edited([](json& j) { j["options"]["num_pol"] = 4.5; }),
              "options.num_pol: expected an integer");
  expectError(edited([](json& j) { j["iteration"] = -1; }), "iteration: out of range");
  expectError(edited([](json& j) { j["request"]["p"] = json::array({1, 2}); }),
              "request.p: expected 3 finite numbers, got an array of 2");
  expectError(edited([](json& j) { j["rejections"].erase("voxel"); }), "rejections.voxel: missing");
  expectError(edited([](json& j) { j["schema"] = "something-else"; }), "schema");
  expectError(edited([](json& j) { j["version"] = 99; }), "version 99");
  // Breakpoints that do not match the pieces.
  expectError(edited([](json& j) { j["request"]["others"][0]["trajectory"]["times"].push_back(1e6); }),
              "request.others[0].trajectory");
}

TEST(PlanJson, LoadNamesTheFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "plan_json_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "broken.json").string();
  {
    std::ofstream f(path);
    f << "{\"schema\": ";
  }
  try {
    io::loadPlanDump(path);
    ADD_FAILURE() << "accepted a truncated file";
  } catch (const io::PlanJsonError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
  }
  EXPECT_THROW(io::loadPlanDump((dir / "absent.json").string()), io::PlanJsonError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace mader
