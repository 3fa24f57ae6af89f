#include "mader_io/plan_json.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>
#include <vector>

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

const char* kindName(OtherTrajectory::Kind k) {
  return k == OtherTrajectory::Kind::kAgent ? "agent" : "dynamic_obstacle";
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
json write(OtherTrajectory::Kind k) { return kindName(k); }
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

// --- reading ----------------------------------------------------------------------------------

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw PlanJsonError((path.empty() ? std::string() : path + ": ") + what);
}

std::string got(const json& v) {
  if (v.is_null()) return ", got null";
  if (v.is_object()) return ", got an object";
  if (v.is_array()) return ", got an array";
  if (v.is_string()) return ", got a string";
  if (v.is_boolean()) return ", got a boolean";
  return ", got " + v.dump();
}

template <class T>
void read(const json& v, T& x, const std::string& path);  // a struct, by its fields (below)

void read(const json& v, double& x, const std::string& path) {
  if (v.is_null()) fail(path, "not a finite number (null: NaN or an infinity was written)");
  if (!v.is_number()) fail(path, "expected a number" + got(v));
  x = v.get<double>();
  if (!std::isfinite(x)) fail(path, "not a finite number");
}
template <class I>
void readInteger(const json& v, I& x, const std::string& path) {
  if (!v.is_number_integer()) {
    fail(path, v.is_number() ? "expected an integer, got " + v.dump() : "expected an integer" + got(v));
  }
  using L = std::numeric_limits<I>;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(L::max())) fail(path, "out of range");
    x = static_cast<I>(u);
    return;
  }
  const auto s = v.get<std::int64_t>();
  if (s < 0 && !L::is_signed) fail(path, "out of range");
  if constexpr (L::is_signed) {
    if (s < static_cast<std::int64_t>(L::min()) || s > static_cast<std::int64_t>(L::max()))
      fail(path, "out of range");
  }
  x = static_cast<I>(s);
}
void read(const json& v, int& x, const std::string& path) { readInteger(v, x, path); }
void read(const json& v, long& x, const std::string& path) { readInteger(v, x, path); }
void read(const json& v, unsigned long& x, const std::string& path) { readInteger(v, x, path); }
void read(const json& v, bool& x, const std::string& path) {
  if (!v.is_boolean()) fail(path, "expected true or false" + got(v));
  x = v.get<bool>();
}
void read(const json& v, std::string& x, const std::string& path) {
  if (!v.is_string()) fail(path, "expected a string" + got(v));
  x = v.get<std::string>();
}
void read(const json& v, Vec3& x, const std::string& path) {
  if (!v.is_array() || v.size() != 3) fail(path, "expected 3 numbers" + got(v));
  for (int k = 0; k < 3; ++k) read(v[k], x[k], path + "[" + std::to_string(k) + "]");
}
void read(const json& v, Workspace& w, const std::string& path) {
  if (!v.is_object()) fail(path, "expected an object with min and max");
  for (const auto& [key, value] : v.items()) {
    if (key != "min" && key != "max") fail(path + "." + key, "unknown field");
  }
  for (const char* side : {"min", "max"}) {
    const std::string p = path + "." + side;
    if (!v.contains(side)) fail(p, "missing");
    const json& a = v[side];
    if (!a.is_array() || a.size() != 3) fail(p, "expected 3 numbers or nulls");
    Vec3& x = side[1] == 'i' ? w.min : w.max;
    const double open = side[1] == 'i' ? -std::numeric_limits<double>::infinity()
                                        : std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      if (a[k].is_null()) x[k] = open;
      else read(a[k], x[k], p + "[" + std::to_string(k) + "]");
    }
  }
  const std::string e = w.validate();
  if (!e.empty()) fail(path, e);
}
void read(const json& v, Mat34& c, const std::string& path) {
  if (!v.is_array() || v.size() != 3) fail(path, "expected 3 axes of [a, b, c, d]" + got(v));
  for (int k = 0; k < 3; ++k) {
    const std::string pk = path + "[" + std::to_string(k) + "]";
    if (!v[k].is_array() || v[k].size() != 4) fail(pk, "expected 4 numbers [a, b, c, d]" + got(v[k]));
    for (int l = 0; l < 4; ++l) read(v[k][l], c(k, l), pk + "[" + std::to_string(l) + "]");
  }
}
std::string expectedName(const json& v, const std::string& names) {
  return "expected one of " + names + (v.is_string() ? ", got \"" + v.get<std::string>() + "\"" : got(v));
}
void read(const json& v, Basis& x, const std::string& path) {
  if (!v.is_string() || !parseBasis(v.get<std::string>(), &x))
    fail(path, expectedName(v, "minvo, bernstein, bspline"));
}
void read(const json& v, OptimizerKind& x, const std::string& path) {
  if (!v.is_string() || !parseOptimizer(v.get<std::string>(), &x))
    fail(path, expectedName(v, optimizerNames()));
}
void read(const json& v, OtherTrajectory::Kind& x, const std::string& path) {
  for (auto k : {OtherTrajectory::Kind::kAgent, OtherTrajectory::Kind::kDynamicObstacle}) {
    if (v.is_string() && v.get<std::string>() == kindName(k)) {
      x = k;
      return;
    }
  }
  fail(path, expectedName(v, "agent, dynamic_obstacle"));
}
template <size_t N>
void read(const json& v, int (&a)[N], const std::string& path) {
  if (!v.is_array() || v.size() != N) fail(path, "expected " + std::to_string(N) + " integers" + got(v));
  for (size_t i = 0; i < N; ++i) read(v[i], a[i], path + "[" + std::to_string(i) + "]");
}
template <class T>
void read(const json& v, std::vector<T>& xs, const std::string& path) {
  if (!v.is_array()) fail(path, "expected an array" + got(v));
  xs.clear();
  xs.reserve(v.size());
  for (size_t i = 0; i < v.size(); ++i) read(v[i], xs.emplace_back(), path + "[" + std::to_string(i) + "]");
}

// What a struct must satisfy beyond its fields' types.
template <class T>
void check(const T&, const std::string&) {}
void check(const PiecewisePolynomial& p, const std::string& path) {
  if (p.times.size() != p.coeffs.size() + 1) {
    fail(path, std::to_string(p.coeffs.size()) + " intervals for " + std::to_string(p.times.size()) +
                   " breakpoints");
  }
  if (const std::string e = p.validate(); !e.empty()) fail(path, e);
}
void check(const PlanDump& d, const std::string& path) {
  if (d.schema != kDumpSchema) fail(path, "schema is \"" + d.schema + "\", not \"" + kDumpSchema + "\"");
  if (d.version != kDumpVersion)
    fail(path, "version " + std::to_string(d.version) + " (this reader reads version " +
                   std::to_string(kDumpVersion) + ")");
}

// A struct: every field it lists must be there, and nothing else.
template <class T>
void read(const json& v, T& x, const std::string& path) {
  if (!v.is_object()) fail(path, "expected an object" + got(v));
  std::vector<std::string> known;
  auto take = [&](const char* key, auto& value) {
    const std::string p = path.empty() ? std::string(key) : path + "." + key;
    known.emplace_back(key);
    auto it = v.find(key);
    if (it == v.end()) fail(p, "missing");
    read(*it, value, p);
  };
  T out;
  Fields<T>::of(take, out);
  for (auto it = v.begin(); it != v.end(); ++it) {
    if (std::find(known.begin(), known.end(), it.key()) == known.end())
      fail(path.empty() ? it.key() : path + "." + it.key(), "unknown field");
  }
  check(out, path);
  x = std::move(out);
}

template <class T>
T readTop(const json& j) {
  T out;
  read(j, out, "");
  return out;
}

}  // namespace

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
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw PlanJsonError(std::string("not valid JSON: ") + e.what());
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
