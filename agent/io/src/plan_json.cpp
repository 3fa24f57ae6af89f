#include "mader_io/plan_json.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>
#include <vector>

#include "mader/strict_json.hpp"

namespace mader::io {

using json = nlohmann::json;

namespace {

// --- the fields of each struct, once for both directions --------------------------------------

template <class T>
struct Fields;

template <>
struct Fields<SearchOptions> {
  template <class V, class O>
  static void of(V& v, O& o) {
    v("samples", o.samples);
    v("bias", o.bias);
    v("voxel_fraction", o.voxel_fraction);
    v("goal_tolerance", o.goal_tolerance);
    v("stop_at_first_complete", o.stop_at_first_complete);
    v("min_progress", o.min_progress);
    v("max_nodes", o.max_nodes);
    v("limit_margin", o.limit_margin);
  }
};

template <>
struct Fields<OptimizerOptions> {
  template <class V, class O>
  static void of(V& v, O& o) {
    v("kind", o.kind);
    v("feasibility_tol", o.feasibility_tol);
    v("limit_margin", o.limit_margin);
    v("dual_ftol_rel", o.dual_ftol_rel);
    v("dual_max_evaluations", o.dual_max_evaluations);
    v("xtol_rel", o.xtol_rel);
    v("ftol_rel", o.ftol_rel);
    v("max_evaluations", o.max_evaluations);
    v("local_max_evaluations", o.local_max_evaluations);
    v("alternating_rounds", o.alternating_rounds);
    v("alternating_evaluations", o.alternating_evaluations);
    v("alternating_keep", o.alternating_keep);
  }
};

template <>
struct Fields<PlannerOptions> {
  template <class V, class O>
  static void of(V& v, O& o) {
    v("num_pol", o.num_pol);
    v("radius", o.radius);
    v("v_max", o.v_max);
    v("a_max", o.a_max);
    v("half_extent", o.half_extent);
    v("basis", o.basis);
    v("gamma", o.gamma);
    v("alloc_factor", o.alloc_factor);
    v("min_duration", o.min_duration);
    v("omega", o.omega);
    v("terminal_hold_s", o.terminal_hold_s);
    v("search", o.search);
    v("optimizer", o.optimizer);
    v("verify_tol", o.verify_tol);
    v("fallback_radius_factor", o.fallback_radius_factor);
    v("workspace_margin", o.workspace_margin);
    v("workspace_start_tolerance", o.workspace_start_tolerance);
  }
};

template <>
struct Fields<PiecewisePolynomial> {
  template <class V, class O>
  static void of(V& v, O& o) {
    v("times", o.times);
    v("coeffs", o.coeffs);
  }
};

template <>
struct Fields<OtherTrajectory> {
  template <class V, class O>
  static void of(V& v, O& o) {
    v("id", o.id);
    v("kind", o.kind);
    v("half_extent", o.half_extent);
    v("trajectory", o.trajectory);
  }
};

template <>
struct Fields<Box> {
  template <class V, class O>
  static void of(V& v, O& o) {
    v("center", o.center);
    v("half_extent", o.half_extent);
  }
};

template <>
struct Fields<PlanRequest> {
  template <class V, class O>
  static void of(V& v, O& o) {
    v("t_in", o.t_in);
    v("p", o.p);
    v("v", o.v);
    v("a", o.a);
    v("terminal_goal", o.terminal_goal);
    v("others", o.others);
    v("static_boxes", o.static_boxes);
    v("workspace", o.workspace);
    v("guide", o.guide);
    v("terminal_hold_s", o.terminal_hold_s);
    v("search_budget_s", o.search_budget_s);
    v("optimizer_budget_s", o.optimizer_budget_s);
  }
};

template <>
struct Fields<SearchRejections> {
  template <class V, class O>
  static void of(V& v, O& o) {
    for (size_t i = 0; i < o.n.size(); ++i) v(toString(static_cast<Rejection>(i)), o.n[i]);
  }
};

template <>
struct Fields<PlanDump> {
  template <class V, class O>
  static void of(V& v, O& o) {
    v("schema", o.schema);
    v("version", o.version);
    v("agent", o.agent);
    v("iteration", o.iteration);
    v("t", o.t);
    v("outcome", o.outcome);
    v("status", o.status);
    v("message", o.message);
    v("setup_ms", o.setup_ms);
    v("search_ms", o.search_ms);
    v("opt_ms", o.opt_ms);
    v("total_ms", o.total_ms);
    v("iteration_ms", o.iteration_ms);
    v("search_nodes", o.search_nodes);
    v("fallback_used", o.fallback_used);
    v("rejections", o.rejections);
    v("options", o.options);
    v("request", o.request);
  }
};

// --- enums ------------------------------------------------------------------------------------

const char* kindName(TrajectoryKind k) {
  return k == TrajectoryKind::kAgent ? "agent" : "dynamic_obstacle";
}

// --- writing ----------------------------------------------------------------------------------

template <class T>
json write(const T& x);  // a struct, by its fields (below)

json write(double x) { return x; }  // NaN and infinities become null
json write(int x) { return x; }
json write(long x) { return x; }
json write(unsigned long x) { return x; }
json write(bool x) { return x; }
json write(const std::string& x) { return x; }
json write(const Vec3& x) { return json::array({x.x(), x.y(), x.z()}); }
// An unbounded side of the workspace is null (an infinity), as in the run log.
json write(const Workspace& w) { return json{{"min", write(w.min)}, {"max", write(w.max)}}; }
json write(const Mat34& c) {
  json axes = json::array();
  for (int k = 0; k < 3; ++k) axes.push_back(json::array({c(k, 0), c(k, 1), c(k, 2), c(k, 3)}));
  return axes;
}
json write(Basis b) { return toString(b); }
json write(OptimizerKind k) { return toString(k); }
json write(TrajectoryKind k) { return kindName(k); }
template <size_t N>
json write(const int (&a)[N]) {
  json out = json::array();
  for (size_t i = 0; i < N; ++i) out.push_back(a[i]);
  return out;
}
template <class T>
json write(const std::vector<T>& xs) {
  json out = json::array();
  for (const T& x : xs) out.push_back(write(x));
  return out;
}
template <class T>
json write(const T& x) {
  json out = json::object();
  auto put = [&](const char* key, const auto& value) { out[key] = write(value); };
  Fields<T>::of(put, x);
  return out;
}

// --- reading: strict (mader/strict_json.hpp), and every field a struct lists, nothing else --

// What a struct must satisfy beyond its fields' types.
template <class T>
void check(const T&) {}
void check(const PiecewisePolynomial& p) { strict_json::checkPiecewise(p); }
void check(const PlanDump& d) {
  if (d.schema != kDumpSchema) {
    strict_json::fail("schema is \"" + d.schema + "\", not \"" + kDumpSchema + "\"");
  }
  if (d.version != kDumpVersion) {
    strict_json::fail("version " + std::to_string(d.version) + " (this reader reads version " +
                      std::to_string(kDumpVersion) + ")");
  }
}

// A workspace (under `key` of v) has min and max and nothing else.
void onlyWorkspaceFields(const json& v, const char* key) {
  auto it = v.find(key);
  if (it == v.end() || !it->is_object()) return;
  try {
    strict_json::onlyFields(*it, {"min", "max"});
  } catch (strict_json::Error& e) {
    e.prependKey(key);
    throw;
  }
}

// A struct: every field it lists must be there, and nothing else.
template <class T>
struct FieldsReader {
  static void read(const json& v, T& x) {
    strict_json::requireObject(v);
    std::vector<std::string> known;
    auto take = [&](const char* key, auto& value) {
      known.emplace_back(key);
      if constexpr (std::is_same_v<std::decay_t<decltype(value)>, Workspace>) {
        onlyWorkspaceFields(v, key);
      }
      strict_json::field(v, key, value);
    };
    T out;
    Fields<T>::of(take, out);
    strict_json::onlyFields(v, known);
    check(out);
    x = std::move(out);
  }
};

template <class E>
struct NameReader {
  static void read(const json& v, E& x) {
    if constexpr (std::is_same_v<E, Basis>) {
      strict_json::readName(v, std::initializer_list<Basis>{Basis::kMinvo, Basis::kBernstein, Basis::kBSpline},
                            [](Basis b) { return toString(b); }, x);
    } else if constexpr (std::is_same_v<E, OptimizerKind>) {
      strict_json::readName(v, allOptimizers(), [](OptimizerKind k) { return toString(k); }, x);
    } else {
      strict_json::readName(v,
                            std::initializer_list<TrajectoryKind>{TrajectoryKind::kAgent,
                                                                  TrajectoryKind::kDynamicObstacle},
                            kindName, x);
    }
  }
};

template <class T>
T readTop(const json& j) {
  T out;
  try {
    strict_json::read(j, out);
  } catch (const strict_json::Error& e) {
    throw PlanJsonError(e.what());
  }
  return out;
}

}  // namespace
}  // namespace mader::io

// How the strict reader reads the planning structs and their enums.
namespace mader::strict_json {
template <>
struct Reader<SearchOptions> : io::FieldsReader<SearchOptions> {};
template <>
struct Reader<OptimizerOptions> : io::FieldsReader<OptimizerOptions> {};
template <>
struct Reader<PlannerOptions> : io::FieldsReader<PlannerOptions> {};
template <>
struct Reader<PiecewisePolynomial> : io::FieldsReader<PiecewisePolynomial> {};
template <>
struct Reader<OtherTrajectory> : io::FieldsReader<OtherTrajectory> {};
template <>
struct Reader<Box> : io::FieldsReader<Box> {};
template <>
struct Reader<PlanRequest> : io::FieldsReader<PlanRequest> {};
template <>
struct Reader<SearchRejections> : io::FieldsReader<SearchRejections> {};
template <>
struct Reader<io::PlanDump> : io::FieldsReader<io::PlanDump> {};
template <>
struct Reader<Basis> : io::NameReader<Basis> {};
template <>
struct Reader<OptimizerKind> : io::NameReader<OptimizerKind> {};
template <>
struct Reader<TrajectoryKind> : io::NameReader<TrajectoryKind> {};
}  // namespace mader::strict_json

namespace mader::io {

json toJson(const PlannerOptions& o) { return write(o); }
json toJson(const PlanRequest& r) { return write(r); }
json toJson(const SearchRejections& r) { return write(r); }
json toJson(const PlanDump& d) { return write(d); }
PlannerOptions plannerOptionsFromJson(const json& j) { return readTop<PlannerOptions>(j); }
PlanRequest planRequestFromJson(const json& j) { return readTop<PlanRequest>(j); }
SearchRejections rejectionsFromJson(const json& j) { return readTop<SearchRejections>(j); }
PlanDump planDumpFromJson(const json& j) { return readTop<PlanDump>(j); }

std::string writePlanDump(const PlanDump& d) { return toJson(d).dump() + "\n"; }

PlanDump readPlanDump(const std::string& text) {
  json j;
  try {
    j = strict_json::parse(text);
  } catch (const strict_json::Error& e) {
    throw PlanJsonError(e.what());
  }
  return planDumpFromJson(j);
}

PlanDump loadPlanDump(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw PlanJsonError(path + ": cannot be read");
  std::ostringstream text;
  text << f.rdbuf();
  if (f.bad()) throw PlanJsonError(path + ": cannot be read");
  try {
    return readPlanDump(text.str());
  } catch (const PlanJsonError& e) {
    throw PlanJsonError(path + ": " + e.what());
  }
}

}  // namespace mader::io
