#include "mader_sim/fault_shim.hpp"

#include <charconv>
#include <cstdio>

#include "mader/parse.hpp"
#include "mader_sim/id_list.hpp"

namespace mader::sim {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

bool validDelay(double s) { return std::isfinite(s) && s >= 0.0 && s <= kMaxFaultDelay; }
bool validProbability(double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; }

// The shortest text that reads back as exactly x.
std::string shortestNumber(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, r.ptr);
}

// A duration in ms when that text reads back exactly (as parseDuration reads it), else in s.
std::string duration(double s) {
  const double ms = s * 1000.0;
  return ms / 1000.0 == s ? shortestNumber(ms) + "ms" : shortestNumber(s) + "s";
}

// A plain number taking the whole of `text` (mader/parse.hpp), finite.
bool parseNumber(const std::string& text, double* out, std::string* err) {
  switch (mader::parseNumber(text, out)) {
    case NumberStatus::kOk: return true;
    case NumberStatus::kNotANumber: *err = "expected a number, got '" + text + "'"; return false;
    case NumberStatus::kNotFinite: *err = "expected a finite number, got '" + text + "'"; return false;
  }
  return false;
}

// A number followed by "ms" or "s" (a bare 0 needs no unit).
bool parseDuration(const std::string& text, double* out, std::string* err) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ec != std::errc() || r.ptr == text.data()) {
    *err = "expected a duration such as 20ms or 0.5s, got '" + text + "'";
    return false;
  }
  const std::string unit(r.ptr, end);
  if (unit == "ms") {
    *out = v / 1000.0;
  } else if (unit == "s") {
    *out = v;
  } else if (unit.empty()) {
    if (v != 0.0) {
      *err = "duration '" + text + "' needs a unit (ms or s)";
      return false;
    }
    *out = 0.0;
  } else {
    *err = "unknown unit '" + unit + "' in '" + text + "' (use ms or s)";
    return false;
  }
  return true;
}

bool parseJitterKind(const std::string& s, JitterKind* k) {
  for (JitterKind c :
       {JitterKind::kNone, JitterKind::kUniform, JitterKind::kNormal, JitterKind::kExponential}) {
    if (s == toString(c)) {
      *k = c;
      return true;
    }
  }
  return false;
}

// Parses one "key=value" item into *spec; on error *err says why (without the item).
bool parseItem(const std::string& key, const std::string& value, FaultSpec* spec,
               std::string* err) {
  const size_t colon = value.find(':');
  const std::string head = trimmed(value.substr(0, colon));
  const std::string tail =
      colon == std::string::npos ? std::string() : trimmed(value.substr(colon + 1));
  if (key == "delay") return parseDuration(value, &spec->delay_s, err);
  if (key == "loss") return parseNumber(value, &spec->loss, err);
  if (key == "dup") return parseNumber(value, &spec->dup, err);
  if (key == "jitter") {
    JitterKind kind = JitterKind::kNone;
    if (!parseJitterKind(head, &kind)) {
      *err = "unknown jitter kind '" + head + "' (use none, uniform, normal or exponential)";
      return false;
    }
    if (kind == JitterKind::kNone) {
      if (colon != std::string::npos) {
        *err = "jitter 'none' takes no parameter";
        return false;
      }
      spec->jitter = Jitter{};
      return true;
    }
    if (colon == std::string::npos) {
      *err = std::string("jitter '") + toString(kind) + "' needs a parameter, e.g. " +
             toString(kind) + ":20ms";
      return false;
    }
    spec->jitter.kind = kind;
    return parseDuration(tail, &spec->jitter.param_s, err);
  }
  if (key == "reorder") {
    if (!parseNumber(head, &spec->reorder, err)) return false;
    return colon == std::string::npos || parseDuration(tail, &spec->reorder_s, err);
  }
  *err = "unknown key '" + key + "' (use delay, jitter, loss, dup or reorder)";
  return false;
}

double clampOr0(double x, double hi) { return std::isnan(x) ? 0.0 : std::clamp(x, 0.0, hi); }

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

const char* toString(JitterKind k) {
  switch (k) {
    case JitterKind::kNone:
      return "none";
    case JitterKind::kUniform:
      return "uniform";
    case JitterKind::kNormal:
      return "normal";
    case JitterKind::kExponential:
      return "exponential";
  }
  return "unknown";
}

std::string FaultSpec::validate() const {
  const auto delayError = [](const char* name, double v) {
    return std::string(name) + " must be finite, >= 0 and <= " + shortestNumber(kMaxFaultDelay) +
           " s (got " + shortestNumber(v) + " s)";
  };
  const auto probabilityError = [](const char* name, double v) {
    return std::string(name) + " must be a probability in [0, 1] (got " + shortestNumber(v) + ")";
  };
  if (!validDelay(delay_s)) return delayError("delay", delay_s);
  switch (jitter.kind) {
    case JitterKind::kNone:
    case JitterKind::kUniform:
    case JitterKind::kNormal:
    case JitterKind::kExponential:
      break;
    default:
      return "jitter kind is not one of none, uniform, normal, exponential";
  }
  if (!validDelay(jitter.param_s)) return delayError("jitter parameter", jitter.param_s);
  if (!validProbability(loss)) return probabilityError("loss", loss);
  if (!validProbability(dup)) return probabilityError("dup", dup);
  if (!validProbability(reorder)) return probabilityError("reorder", reorder);
  if (!validDelay(reorder_s)) return delayError("reorder hold-back", reorder_s);
  return {};
}

bool FaultSpec::none() const {
  const bool no_jitter = jitter.kind == JitterKind::kNone || jitter.param_s == 0.0;
  const bool no_reorder = reorder == 0.0 || reorder_s == 0.0;
  return delay_s == 0.0 && no_jitter && loss == 0.0 && dup == 0.0 && no_reorder;
}

std::string parseFaultSpec(const std::string& text, FaultSpec* out) {
  FaultSpec spec;
  std::vector<std::string> seen;
  if (!trimmed(text).empty()) {
    size_t begin = 0;
    while (true) {
      const size_t comma = text.find(',', begin);
      const std::string item =
          trimmed(text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
      const std::string where = "fault spec item '" + item + "': ";
      if (item.empty()) return "fault spec '" + text + "': empty item (stray comma?)";
      const size_t eq = item.find('=');
      if (eq == std::string::npos) return where + "expected key=value";
      const std::string key = trimmed(item.substr(0, eq));
      const std::string value = trimmed(item.substr(eq + 1));
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
        return where + "key '" + key + "' given twice";
      }
      seen.push_back(key);
      std::string err;
      if (!parseItem(key, value, &spec, &err)) return where + err;
      // The items before this one were valid, so whatever is wrong now is this item's.
      if (std::string e = spec.validate(); !e.empty()) return where + e;
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
  }
  if (std::string e = spec.validate(); !e.empty()) return "fault spec: " + e;
  *out = spec;
  return {};
}

std::string formatFaultSpec(const FaultSpec& s) {
  std::vector<std::string> items;
  if (s.delay_s != 0.0) items.push_back("delay=" + duration(s.delay_s));
  if (s.jitter.kind != JitterKind::kNone) {
    items.push_back(std::string("jitter=") + toString(s.jitter.kind) + ":" +
                    duration(s.jitter.param_s));
  }
  if (s.loss != 0.0) items.push_back("loss=" + shortestNumber(s.loss));
  if (s.dup != 0.0) items.push_back("dup=" + shortestNumber(s.dup));
  if (s.reorder != 0.0 || s.reorder_s != FaultSpec().reorder_s) {
    items.push_back("reorder=" + shortestNumber(s.reorder) + ":" + duration(s.reorder_s));
  }
  std::string text;
  for (size_t i = 0; i < items.size(); ++i) text += (i > 0 ? "," : "") + items[i];
  return text;
}

std::string FaultCounters::summary() const {
  char buf[256];
  std::snprintf(
      buf, sizeof(buf),
      "handed=%llu delivered=%llu dropped=%llu duplicated=%llu reordered=%llu "
      "delay_mean_ms=%.3f delay_max_ms=%.3f",
      static_cast<unsigned long long>(handed), static_cast<unsigned long long>(delivered),
      static_cast<unsigned long long>(dropped), static_cast<unsigned long long>(duplicated),
      static_cast<unsigned long long>(reordered), 1000.0 * meanDelay(), 1000.0 * delay_max_s);
  return buf;
}

uint64_t deriveSeed(uint64_t base, uint64_t a, uint64_t b) {
  return splitmix64(splitmix64(splitmix64(base) ^ a) ^ b);
}

FaultShim::FaultShim(const FaultSpec& spec, uint64_t seed)
    : spec_(spec), error_(spec.validate()), rng_(seed) {
  if (error_.empty()) return;
  spec_.delay_s = clampOr0(spec_.delay_s, kMaxFaultDelay);
  spec_.jitter.param_s = clampOr0(spec_.jitter.param_s, kMaxFaultDelay);
  if (spec_.jitter.kind != JitterKind::kUniform && spec_.jitter.kind != JitterKind::kNormal &&
      spec_.jitter.kind != JitterKind::kExponential) {
    spec_.jitter.kind = JitterKind::kNone;
  }
  spec_.loss = clampOr0(spec_.loss, 1.0);
  spec_.dup = clampOr0(spec_.dup, 1.0);
  spec_.reorder = clampOr0(spec_.reorder, 1.0);
  spec_.reorder_s = clampOr0(spec_.reorder_s, kMaxFaultDelay);
}

double FaultShim::uniform01() { return sim::uniform01(rng_); }

double FaultShim::copyDelay(double u1, double u2, double u_reorder, bool* held) const {
  double d = spec_.delay_s;
  const double p = spec_.jitter.param_s;
  switch (spec_.jitter.kind) {
    case JitterKind::kNone:
      break;
    case JitterKind::kUniform:
      d += p * u1;
      break;
    case JitterKind::kNormal: {
      // Box-Muller; 1 - u1 is in (0, 1], so the logarithm is finite.
      const double z = std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(kTwoPi * u2);
      d = std::max(0.0, d + p * z);  // truncated at 0 of the total delay
      break;
    }
    case JitterKind::kExponential:  // by inversion
      d -= p * std::log(1.0 - u1);
      break;
  }
  *held = u_reorder < spec_.reorder;
  if (*held) d += spec_.reorder_s;
  return d;
}

std::vector<double> FaultShim::schedule(double now) {
  double u[kDrawsPerMessage];
  for (double& x : u) x = uniform01();
  ++counters_.handed;
  std::vector<double> release;
  // u < p: never for p = 0, always for p = 1.
  if (u[0] < spec_.loss) {
    ++counters_.dropped;
    return release;
  }
  const int copies = u[1] < spec_.dup ? 2 : 1;
  for (int c = 0; c < copies; ++c) {
    bool held = false;
    const double d = copyDelay(u[2 + 3 * c], u[3 + 3 * c], u[4 + 3 * c], &held);
    release.push_back(now + d);
    ++counters_.delivered;
    if (held) ++counters_.reordered;
    counters_.delay_sum_s += d;
    counters_.delay_max_s = std::max(counters_.delay_max_s, d);
  }
  if (copies == 2) {
    ++counters_.duplicated;
    if (release[1] < release[0]) std::swap(release[0], release[1]);
  }
  return release;
}

std::string parsePartition(const std::string& text, Partition* out) {
  const std::string t = trimmed(text);
  const size_t at = t.find('@');
  if (at == std::string::npos) return "partition '" + text + "': expected IDS@T0-T1, e.g. 0,1,2@2-4";
  Partition p;
  std::string err;
  const std::string ids = t.substr(0, at), window = t.substr(at + 1);
  const std::string ie = parseIdList(ids, &p.group);
  if (!ie.empty()) return "partition " + ie;
  const size_t dash = window.find('-', 1);
  if (dash == std::string::npos) return "partition '" + text + "': expected the window T0-T1 after '@'";
  if (!parseNumber(trimmed(window.substr(0, dash)), &p.t0, &err) ||
      !parseNumber(trimmed(window.substr(dash + 1)), &p.t1, &err))
    return "partition '" + text + "': " + err;
  if (!std::isfinite(p.t0) || !std::isfinite(p.t1) || !(p.t0 < p.t1) || std::fabs(p.t0) > 1e6 ||
      std::fabs(p.t1) > 1e6)
    return "partition '" + text + "': the window needs finite T0 < T1";
  *out = std::move(p);
  return {};
}

}  // namespace mader::sim
