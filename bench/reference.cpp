#include "reference.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace mader::bench {

using json = nlohmann::ordered_json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Linear interpolation between order statistics, +inf kept (a failure is the worst ratio).
double quantileWithInf(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return kNaN;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  if (i + 1 >= sorted.size()) return sorted.back();
  const double f = pos - static_cast<double>(i);
  if (std::isinf(sorted[i + 1])) return f > 0.0 || std::isinf(sorted[i]) ? sorted[i + 1] : sorted[i];
  return sorted[i] + f * (sorted[i + 1] - sorted[i]);
}

std::string formatHold(double hold) {
  std::ostringstream s;
  s << hold;
  return s.str();
}

}  // namespace

std::string suiteKey(const std::string& suite, const std::string& basis, double hold, unsigned seed) {
  return suite + "/" + basis + "/hold=" + formatHold(hold) + "/seed=" + std::to_string(seed);
}

std::string dumpsKey(const std::string& name) { return "dumps:" + name + "/hold=dumped"; }

void mergeReference(const std::string& key, const ReferenceEntry& fresh, Reference* ref) {
  auto it = ref->entries.find(key);
  if (it == ref->entries.end()) {
    ref->entries[key] = fresh;
    return;
  }
  ReferenceEntry& old = it->second;
  auto better = [](double a, double b) { return std::isfinite(a) && !(a >= b); };  // a < b or b NaN
  if (!fresh.files.empty() || !old.files.empty()) {
    for (size_t i = 0; i < fresh.files.size(); ++i) {
      const auto f = std::find(old.files.begin(), old.files.end(), fresh.files[i]);
      if (f == old.files.end()) {
        old.files.push_back(fresh.files[i]);
        old.cost.push_back(fresh.cost[i]);
        old.by.push_back(fresh.by[i]);
        continue;
      }
      const size_t k = static_cast<size_t>(f - old.files.begin());
      if (better(fresh.cost[i], old.cost[k])) {
        old.cost[k] = fresh.cost[i];
        old.by[k] = fresh.by[i];
      }
    }
    return;
  }
  for (size_t i = 0; i < fresh.cost.size(); ++i) {
    if (i >= old.cost.size()) {
      old.cost.push_back(fresh.cost[i]);
      old.by.push_back(fresh.by[i]);
    } else if (better(fresh.cost[i], old.cost[i])) {
      old.cost[i] = fresh.cost[i];
      old.by[i] = fresh.by[i];
    }
  }
}

std::string loadReference(const std::string& path, Reference* out) {
  std::ifstream f(path);
  if (!f) return "cannot read " + path;
  json j;
  try {
    j = json::parse(f);
  } catch (const json::exception& e) {
    return path + ": not JSON: " + e.what();
  }
  const std::string where = path + ": ";
  if (!j.is_object() || j.value("schema", "") != kReferenceSchema)
    return where + "schema is not \"" + kReferenceSchema + "\"";
  if (!j.contains("version") || !j["version"].is_number_integer() ||
      j["version"].get<int>() != kReferenceVersion)
    return where + "version is not " + std::to_string(kReferenceVersion);
  if (!j.contains("entries") || !j["entries"].is_object()) return where + "no \"entries\" object";
  Reference ref;
  if (j.contains("settings") && j["settings"].is_object()) {
    for (auto it = j["settings"].begin(); it != j["settings"].end(); ++it) {
      if (!it.value().is_string()) return where + "settings." + it.key() + ": expected a string";
      ref.settings[it.key()] = it.value().get<std::string>();
    }
  }
  for (auto it = j["entries"].begin(); it != j["entries"].end(); ++it) {
    const std::string w = where + "entries." + it.key() + ": ";
    const json& e = it.value();
    if (!e.is_object() || !e.contains("cost") || !e["cost"].is_array() || !e.contains("by") ||
        !e["by"].is_array() || e["by"].size() != e["cost"].size())
      return w + "expected {cost: [...], by: [...]} of equal length";
    ReferenceEntry re;
    for (const json& c : e["cost"]) {
      if (c.is_null()) {
        re.cost.push_back(kNaN);
      } else if (c.is_number() && std::isfinite(c.get<double>()) && c.get<double>() >= 0.0) {
        re.cost.push_back(c.get<double>());
      } else {
        return w + "a cost is not a number >= 0 or null";
      }
    }
    for (const json& b : e["by"]) {
      if (!b.is_string()) return w + "\"by\" holds a non-string";
      re.by.push_back(b.get<std::string>());
    }
    if (e.contains("files")) {
      if (!e["files"].is_array() || e["files"].size() != re.cost.size())
        return w + "\"files\" must list one name per cost";
      for (const json& n : e["files"]) {
        if (!n.is_string()) return w + "\"files\" holds a non-string";
        re.files.push_back(n.get<std::string>());
      }
    }
    ref.entries[it.key()] = std::move(re);
  }
  *out = std::move(ref);
  return {};
}

std::string saveReference(const std::string& path, const Reference& ref) {
  json j = {{"schema", kReferenceSchema}, {"version", kReferenceVersion}};
  j["settings"] = json::object();
  for (const auto& [k, v] : ref.settings) j["settings"][k] = v;
  j["entries"] = json::object();
  for (const auto& [key, e] : ref.entries) {
    json cost = json::array();
    for (double c : e.cost) {
      if (std::isfinite(c)) {
        cost.push_back(c);
      } else {
        cost.push_back(nullptr);
      }
    }
    json je = {{"cost", cost}, {"by", e.by}};
    if (!e.files.empty()) je["files"] = e.files;
    j["entries"][key] = je;
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    if (!f) return "cannot write " + tmp;
    // One entry per line, so that a diff of the file shows which entries changed.
    f << "{\"schema\": " << json(kReferenceSchema).dump() << ", \"version\": " << kReferenceVersion
      << ",\n \"settings\": " << j["settings"].dump() << ",\n \"entries\": {";
    bool first = true;
    for (auto it = j["entries"].begin(); it != j["entries"].end(); ++it) {
      f << (first ? "\n  " : ",\n  ") << json(it.key()).dump() << ": " << it.value().dump(-1, ' ', false);
      first = false;
    }
    f << "\n}}\n";
    if (!f) return "cannot write " + tmp;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return "cannot rename " + tmp + " to " + path;
  return {};
}

double costRatio(bool success, double cost, double reference) {
  if (!std::isfinite(reference) || !(reference > 0.0)) return kNaN;
  if (!success || !std::isfinite(cost)) return std::numeric_limits<double>::infinity();
  return cost / reference;
}

RatioSummary summarizeRatios(const std::vector<double>& ratios) {
  RatioSummary s;
  std::vector<double> v;
  for (double r : ratios) {
    if (std::isnan(r)) continue;
    v.push_back(r);
    if (std::isinf(r)) ++s.failures;
  }
  s.referenced = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = quantileWithInf(v, 0.5);
  s.p95 = quantileWithInf(v, 0.95);
  s.below = v.front();
  return s;
}

}  // namespace mader::bench
