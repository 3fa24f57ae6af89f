// The optimizer's configurations by name, and the entry point that runs the chosen one.
#include "mader/optimizer.hpp"

#include "optimizer_solvers.hpp"

namespace mader {

const char* toString(OptimizerKind k) {
  switch (k) {
    case OptimizerKind::kAuglagMma: return "auglag-mma";
    case OptimizerKind::kMma: return "mma";
    case OptimizerKind::kSlsqp: return "slsqp";
    case OptimizerKind::kAlternating: return "alt-slsqp";
    case OptimizerKind::kAlternatingAuglagMma: return "alt-auglag-mma";
  }
  return "unknown";
}

const std::vector<OptimizerKind>& allOptimizers() {
  static const std::vector<OptimizerKind> all = {
      OptimizerKind::kAlternating, OptimizerKind::kAlternatingAuglagMma, OptimizerKind::kAuglagMma,
      OptimizerKind::kMma, OptimizerKind::kSlsqp};
  return all;
}

std::string optimizerNames() {
  std::string out;
  for (OptimizerKind k : allOptimizers()) out += (out.empty() ? "" : ", ") + std::string(toString(k));
  return out;
}

bool parseOptimizer(const std::string& s, OptimizerKind* out) {
  for (OptimizerKind k : allOptimizers()) {
    if (s == toString(k)) {
      *out = k;
      return true;
    }
  }
  return false;
}

OptimizerResult optimizeTrajectory(const OptimizerProblem& p, const std::vector<Vec3>& q_init,
                                   const std::vector<Plane>& planes_init,
                                   const OptimizerOptions& o, double budget_s) {
  if (o.kind == OptimizerKind::kAlternating || o.kind == OptimizerKind::kAlternatingAuglagMma) {
    return internal::optimizeAlternating(p, q_init, planes_init, o, budget_s);
  }
  return internal::optimizeJoint(p, q_init, planes_init, o, budget_s);
}

}  // namespace mader
