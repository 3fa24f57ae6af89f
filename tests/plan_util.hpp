// Plan requests for the planner tests.
#pragma once

#include "mader/planner.hpp"

namespace mader::test {

// A request to plan from rest at p, at time t_in, towards goal, with budget_s (s) for the search
// and for the optimizer each; no obstacles, boxes or other agents.
inline PlanRequest restRequest(double t_in, const Vec3& p, const Vec3& goal, double budget_s) {
  PlanRequest r;
  r.t_in = t_in;
  r.p = p;
  r.terminal_goal = goal;
  r.search_budget_s = r.optimizer_budget_s = budget_s;
  return r;
}

}  // namespace mader::test
