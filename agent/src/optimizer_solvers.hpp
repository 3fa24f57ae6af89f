// The optimizer's two families of solvers, behind optimizeTrajectory (optimizer.cpp).
#pragma once

#include <vector>

#include "mader/optimizer.hpp"

namespace mader::internal {

// AUGLAG + MMA, MMA or SLSQP on the joint problem (control points and planes): optimizer_joint.cpp.
OptimizerResult optimizeJoint(const OptimizerProblem& p, const std::vector<Vec3>& q_init,
                              const std::vector<Plane>& planes_init, const OptimizerOptions& o,
                              double budget_s);

// The alternation of planes (max-margin LPs) and control points (SLSQP, or the augmented
// Lagrangian over MMA): optimizer_alternating.cpp.
OptimizerResult optimizeAlternating(const OptimizerProblem& p, const std::vector<Vec3>& q_init,
                                    const std::vector<Plane>& planes_init,
                                    const OptimizerOptions& o, double budget_s);

}  // namespace mader::internal
