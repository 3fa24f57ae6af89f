// Seeded random planning problems for the benchmark and the planner property tests: each
// problem carries the planner request and the true motion of every other object, so that a
// plan can be checked independently of the planner's machinery.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "mader/planner.hpp"
#include "mader_sim/models.hpp"
#include "mader_obstacles/verify.hpp"

namespace mader::bench {

// kCrowd: a busy neighbourhood close to a real swap: 16 other agents' committed plans
// (crossing the way ahead, milling around, some at rest), 12 trefoil obstacles and 8 pillars,
// all within reach of the sphere S.
enum class Suite { kEmpty, kStatic, kDynamic, kAgents, kMixed, kCrowd };
const char* toString(Suite s);
bool parseSuite(const std::string& s, Suite* out);
const std::vector<Suite>& allSuites();

struct Problem {
  PlanRequest request;
  // The true motion of every other object (agents: their committed trajectory; dynamic
  // obstacles: the model, not the prediction; static boxes), with true half-extents.
  std::vector<verify::MovingBox> truth;
};

// Builds problem `index` of a suite from `seed` (deterministic). `options` supplies the own
// half-extent and limits, so the start state is kept within them.
Problem makeProblem(Suite suite, unsigned seed, int index, const PlannerOptions& options);

struct CheckResult {
  bool ok = false;
  std::string why;  // empty when ok
  double safety_ratio = 0.0;
};

// Independent check of a successful plan: dense (1 ms) box-overlap test against the true
// motion over [t_in, t_f], velocity and acceleration limits on dense samples, the start state
// matched exactly (1e-9), the plan ending at rest, and the box inside the request's workspace
// on dense samples (verify::checkWorkspace).
CheckResult checkPlan(const Problem& problem, const PlanResult& result,
                      const PlannerOptions& options);

}  // namespace mader::bench
