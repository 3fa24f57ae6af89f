#include "mader/strict_json.hpp"

namespace mader::strict_json {

Error::Error(std::string path, std::string message)
    : std::runtime_error(message), path_(std::move(path)), message_(std::move(message)) {
  update();
}

void Error::prependKey(const std::string& key) {
  path_ = path_.empty() ? key : (path_[0] == '[' ? key + path_ : key + "." + path_);
  update();
}

void Error::prependIndex(size_t i) {
  const std::string index = "[" + std::to_string(i) + "]";
  path_ = path_.empty() || path_[0] == '[' ? index + path_ : index + "." + path_;
  update();
}

void Error::update() { text_ = path_.empty() ? message_ : path_ + ": " + message_; }

void fail(const std::string& message) { throw Error("", message); }

json parse(const std::string& text) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    // Without nlohmann's "[json.exception.parse_error.101] " and, for one line, its "parse
    // error at line 1, ": the line number that matters is the caller's.
    std::string why = e.what();
    if (auto k = why.find("] "); why.rfind("[json.exception.", 0) == 0 && k != std::string::npos) {
      why = why.substr(k + 2);
    }
    const std::string at = "parse error at line 1, ";
    if (why.rfind(at, 0) == 0) why = why.substr(at.size());
    throw Error("", "not valid JSON: " + why);
  }
}

std::string got(const json& v) {
  if (v.is_array()) return ", got an array of " + std::to_string(v.size());
  return std::string(", got ") + v.type_name();
}

std::string expectedOneOf(const std::vector<std::string>& names, const json& v) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "\"" : ", \"") + n + "\"";
  return "expected one of " + list +
         (v.is_string() ? ", got \"" + v.get<std::string>() + "\"" : got(v));
}

void requireObject(const json& v) {
  if (!v.is_object()) fail("expected an object" + got(v));
}

void onlyFields(const json& v, const std::vector<std::string>& known) {
  for (auto it = v.begin(); it != v.end(); ++it) {
    bool is_known = false;
    for (const std::string& k : known) is_known = is_known || k == it.key();
    if (!is_known) throw Error(it.key(), "unknown field");
  }
}

void read(const json& v, bool& out) {
  if (!v.is_boolean()) fail("expected true or false" + got(v));
  out = v.get<bool>();
}

void read(const json& v, double& out) {
  // Writers write NaN and the infinities as null.
  if (v.is_null()) fail("not a finite number (null: NaN or an infinity was written)");
  if (!v.is_number()) fail("expected a number" + got(v));
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail("not a finite number");
  out = x;
}

void read(const json& v, std::string& out) {
  if (!v.is_string()) fail("expected a string" + got(v));
  out = v.get<std::string>();
}

void read(const json& v, Vec3& out) {
  if (!v.is_array() || v.size() != 3) fail("expected 3 finite numbers" + got(v));
  std::vector<double> x;
  read(v, x);
  out = Vec3(x[0], x[1], x[2]);
}

void read(const json& v, Mat34& out) {
  if (!v.is_array() || v.size() != 3) fail("expected 3 axes of [a, b, c, d]" + got(v));
  for (int k = 0; k < 3; ++k) {
    if (!v[k].is_array() || v[k].size() != 4) {
      throw Error("[" + std::to_string(k) + "]", "expected 4 numbers [a, b, c, d]" + got(v[k]));
    }
  }
  std::vector<std::vector<double>> rows;
  read(v, rows);
  for (int k = 0; k < 3; ++k) {
    for (int l = 0; l < 4; ++l) out(k, l) = rows[k][l];
  }
}

namespace {

// One side of a workspace: 3 numbers, null for an unbounded face (at -open or +open).
void readSide(const json& v, const char* key, double open, Vec3* out) {
  auto it = v.find(key);
  if (it == v.end()) throw Error(key, "missing");
  if (!it->is_array() || it->size() != 3) throw Error(key, "expected 3 numbers or nulls" + got(*it));
  for (int k = 0; k < 3; ++k) {
    const json& x = (*it)[k];
    if (x.is_null()) {
      (*out)[k] = open;
      continue;
    }
    try {
      read(x, (*out)[k]);
    } catch (Error& e) {
      e.prependIndex(k);
      e.prependKey(key);
      throw;
    }
  }
}

}  // namespace

void read(const json& v, Workspace& out) {
  if (!v.is_object()) fail("expected an object with min and max" + got(v));
  Workspace w;
  readSide(v, "min", -std::numeric_limits<double>::infinity(), &w.min);
  readSide(v, "max", std::numeric_limits<double>::infinity(), &w.max);
  if (const std::string e = w.validate(); !e.empty()) fail(e);
  out = w;
}

void readInteger(const json& v, std::int64_t lo, std::uint64_t hi, std::int64_t* s,
                 std::uint64_t* u, bool* negative) {
  if (!v.is_number_integer()) {
    fail(v.is_number() ? "expected an integer, got a fraction" : "expected an integer" + got(v));
  }
  if (v.is_number_unsigned()) {
    *u = v.get<std::uint64_t>();
    if (*u > hi) fail("out of range");
    *negative = false;
    return;
  }
  const std::int64_t x = v.get<std::int64_t>();
  if (x < lo) fail("out of range");
  if (x >= 0 && static_cast<std::uint64_t>(x) > hi) fail("out of range");
  *negative = x < 0;
  *s = x;
  *u = x >= 0 ? static_cast<std::uint64_t>(x) : 0;
}

void checkPiecewise(const PiecewisePolynomial& p) {
  if (p.times.size() != p.coeffs.size() + 1) {
    throw Error("coeffs", std::to_string(p.coeffs.size()) + " intervals for " +
                              std::to_string(p.times.size()) + " breakpoints");
  }
  if (const std::string e = p.validate(); !e.empty()) fail(e);
}

}  // namespace mader::strict_json
