#include "mader_cli/schema.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <system_error>

#include "mader/parse.hpp"
#include "mader_cli/cli.hpp"

namespace mader::cli::schema {

// ---------------------------------------------------------------------------------------------
// Nodes

bool Reader::fail(const std::string& field, int line, const std::string& what) {
  if (error.empty()) error = field + at(line) + ": " + what;
  return false;
}

int lineOf(const YAML::Node& n) {
  if (!n.IsDefined()) return 0;
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

std::string at(int line) { return line > 0 ? " (line " + std::to_string(line) + ")" : ""; }

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  if (n.Tag() == "!") return "the string \"" + n.Scalar() + "\"";
  return "'" + n.Scalar() + "'";
}

std::string fmt(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, r.ptr);
}

std::string fmt(const Vec3& v) {
  return "[" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + "]";
}

bool Map::open(Reader& r, const Value& v) {
  path_ = v.path;
  line_ = v.line;
  if (!v.node.IsMap()) return r.fail(name(), v.line, "expected a map, got " + describe(v.node));
  for (auto it = v.node.begin(); it != v.node.end(); ++it) {
    const YAML::Node& key = it->first;
    if (!key.IsScalar()) return r.fail(name(), lineOf(key), "keys must be plain names");
    const std::string k = key.Scalar();
    for (const auto& f : fields_) {
      if (f.first == k) {
        return r.fail(child(k), lineOf(key),
                      "duplicate key (first at line " + std::to_string(f.second.line) + ")");
      }
    }
    fields_.emplace_back(k, Value{it->second, lineOf(key), child(k)});
  }
  return true;
}

bool Map::allow(Reader& r, const std::vector<std::string>& keys) const {
  for (const auto& f : fields_) {
    if (std::find(keys.begin(), keys.end(), f.first) == keys.end()) {
      std::string list;
      for (const std::string& k : keys) list += (list.empty() ? "" : ", ") + k;
      return r.fail(f.second.path, f.second.line, "unknown key; expected one of: " + list);
    }
  }
  return true;
}

const Value* Map::get(const std::string& key) const {
  for (const auto& f : fields_) {
    if (f.first == key) return &f.second;
  }
  return nullptr;
}

bool openList(Reader& r, const Value& v, size_t max_size, const char* what) {
  if (!v.node.IsSequence()) {
    return r.fail(v.path, v.line, "expected a list, got " + describe(v.node));
  }
  if (v.node.size() > max_size) {
    return r.fail(v.path, v.line,
                  "at most " + std::to_string(max_size) + " " + what + " (got " +
                      std::to_string(v.node.size()) + ")");
  }
  return true;
}

Value element(const Value& list, size_t i) {
  const YAML::Node n = list.node[i];
  return Value{n, lineOf(n) > 0 ? lineOf(n) : list.line, list.path + "[" + std::to_string(i) + "]"};
}

// ---------------------------------------------------------------------------------------------
// Ranges

bool Range::contains(double x) const {
  if (nonzero && x == 0.0) return false;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

std::string Range::text() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  std::string t;
  if (has_lo && has_hi) {
    t = "in " + std::string(lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open ? ")" : "]");
  } else if (has_lo) {
    t = (lo_open ? "> " : ">= ") + fmt(lo);
  } else if (has_hi) {
    t = (hi_open ? "< " : "<= ") + fmt(hi);
  }
  if (nonzero) t += (t.empty() ? "" : ", ") + std::string("!= 0");
  return t;
}

namespace {

// The range an integer of type I may take: r within I's limits.
template <class I>
Range integerRange(const Range& r) {
  Range e = r;
  e.lo = std::max(r.lo, static_cast<double>(std::numeric_limits<I>::min()));
  e.hi = std::min(r.hi, static_cast<double>(std::numeric_limits<I>::max()));
  return e;
}

// The text of an integer range: the upper end is left out when it is only the type's limit.
template <class I>
std::string integerRangeText(const Range& r) {
  const Range e = integerRange<I>(r);
  Range shown = e;
  if (!std::isfinite(r.hi) && std::isfinite(r.lo)) shown.hi = r.hi;
  return shown.text();
}

// A plain scalar (not quoted, not tagged as a string), trimmed of a leading '+'.
bool plainScalar(Reader& r, const Value& v, const char* expected, std::string* out) {
  const YAML::Node& n = v.node;
  const std::string& tag = n.IsDefined() ? n.Tag() : std::string();
  const bool numeric_tag =
      tag == "?" || tag == "tag:yaml.org,2002:float" || tag == "tag:yaml.org,2002:int";
  if (!n.IsScalar() || !numeric_tag) {
    return r.fail(v.path, v.line, std::string("expected ") + expected + ", got " + describe(n));
  }
  *out = n.Scalar();
  if (!out->empty() && out->front() == '+') out->erase(0, 1);
  return true;
}

bool readNumber(Reader& r, const Value& v, double* out) {
  std::string s;
  if (!plainScalar(r, v, "a number", &s)) return false;
  std::string lower = s;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == ".inf" || lower == "-.inf" || lower == ".nan") {
    return r.fail(v.path, v.line, "must be a finite number, got '" + v.node.Scalar() + "'");
  }
  double x = 0.0;
  switch (mader::parseNumber(s, &x)) {
    case NumberStatus::kOk:
      *out = x;
      return true;
    case NumberStatus::kNotANumber:
      return r.fail(v.path, v.line, "expected a number, got " + describe(v.node));
    case NumberStatus::kNotFinite:
      return r.fail(v.path, v.line, "must be a finite number, got '" + v.node.Scalar() + "'");
  }
  return false;
}

template <class I>
bool readInteger(Reader& r, const Value& v, const Range& range, I* out) {
  std::string s;
  if (!plainScalar(r, v, "an integer", &s)) return false;
  long long x = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || res.ptr != s.data() + s.size() ||
      (res.ec != std::errc() && res.ec != std::errc::result_out_of_range)) {
    return r.fail(v.path, v.line, "expected an integer, got " + describe(v.node));
  }
  if (res.ec == std::errc::result_out_of_range ||
      !integerRange<I>(range).contains(static_cast<double>(x))) {
    return r.fail(v.path, v.line,
                  "must be " + integerRangeText<I>(range) + ", got " + v.node.Scalar());
  }
  *out = static_cast<I>(x);
  return true;
}

std::string oneOfText(const std::vector<std::string>& choices) {
  std::string t;
  for (size_t i = 0; i < choices.size(); ++i) {
    t += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  }
  return t;
}

std::string finiteAnd(const Range& range) {
  return range.text().empty() ? std::string("finite") : "finite and " + range.text();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Values

bool readValue(Reader& r, const Value& v, const FieldSpec& f, std::string* out) {
  if (!v.node.IsScalar()) {
    return r.fail(v.path, v.line, "expected a string, got " + describe(v.node));
  }
  const std::string& s = v.node.Scalar();
  if (f.nonempty && s.empty()) return r.fail(v.path, v.line, "must not be empty");
  if (!f.choices.empty() && std::find(f.choices.begin(), f.choices.end(), s) == f.choices.end()) {
    return r.fail(v.path, v.line, "must be " + oneOfText(f.choices) + ", got '" + s + "'");
  }
  *out = s;
  return true;
}

bool readValue(Reader& r, const Value& v, const FieldSpec& f, int* out) {
  return readInteger(r, v, f.range, out);
}

bool readValue(Reader& r, const Value& v, const FieldSpec& f, unsigned* out) {
  return readInteger(r, v, f.range, out);
}

bool readValue(Reader& r, const Value& v, const FieldSpec& f, double* out) {
  double x = 0.0;
  if (!readNumber(r, v, &x)) return false;
  if (!f.range.contains(x)) {
    return r.fail(v.path, v.line, "must be " + f.range.text() + ", got " + v.node.Scalar());
  }
  *out = x;
  return true;
}

bool readValue(Reader& r, const Value& v, const FieldSpec& f, Vec3* out) {
  const YAML::Node& n = v.node;
  if (!n.IsSequence() || n.size() != 3) {
    const std::string got = n.IsSequence() ? std::to_string(n.size()) + " elements" : describe(n);
    return r.fail(v.path, v.line, "expected a list of exactly 3 numbers [x, y, z], got " + got);
  }
  Vec3 x;
  for (int k = 0; k < 3; ++k) {
    const Value e{n[k], lineOf(n[k]) > 0 ? lineOf(n[k]) : v.line,
                  v.path + "[" + std::to_string(k) + "]"};
    if (!readNumber(r, e, &x[k])) return false;
  }
  for (int k = 0; k < 3; ++k) {
    if (!f.range.contains(x[k])) {
      return r.fail(v.path, v.line,
                    "every component must be " + f.range.text() + ", got " + fmt(x));
    }
  }
  *out = x;
  return true;
}

// An empty string is an absent value here, not an error.
std::string checkValue(const FieldSpec& f, const std::string& x) {
  if (x.empty()) return {};
  if (!f.choices.empty() && std::find(f.choices.begin(), f.choices.end(), x) == f.choices.end()) {
    return f.key + " must be " + oneOfText(f.choices) + " (got '" + x + "')";
  }
  return {};
}

std::string checkValue(const FieldSpec& f, int x) {
  if (integerRange<int>(f.range).contains(x)) return {};
  return f.key + " must be " + integerRangeText<int>(f.range) + " (got " + std::to_string(x) + ")";
}

std::string checkValue(const FieldSpec& f, unsigned x) {
  if (integerRange<unsigned>(f.range).contains(x)) return {};
  return f.key + " must be " + integerRangeText<unsigned>(f.range) + " (got " + std::to_string(x) +
         ")";
}

std::string checkValue(const FieldSpec& f, double x) {
  if (std::isfinite(x) && f.range.contains(x)) return {};
  return f.key + " must be " + finiteAnd(f.range) + " (got " + fmt(x) + ")";
}

std::string checkValue(const FieldSpec& f, const Vec3& x) {
  if (x.allFinite() && f.range.contains(x.x()) && f.range.contains(x.y()) &&
      f.range.contains(x.z())) {
    return {};
  }
  return f.key + " must be " + finiteAnd(f.range) + " on every axis (got " + fmt(x) + ")";
}

// Numbers are written in the shortest form that reads back to the same double, as plain
// scalars; strings that are not a choice are double-quoted, so that any text reads back as the
// same string.
void writeValue(YAML::Emitter& out, const FieldSpec& f, const std::string& x) {
  if (f.choices.empty()) out << YAML::DoubleQuoted;
  out << x;
}
void writeValue(YAML::Emitter& out, const FieldSpec&, int x) { out << x; }
void writeValue(YAML::Emitter& out, const FieldSpec&, unsigned x) { out << x; }
void writeValue(YAML::Emitter& out, const FieldSpec&, double x) { out << fmt(x); }
void writeValue(YAML::Emitter& out, const FieldSpec&, const Vec3& x) {
  out << YAML::Flow << YAML::BeginSeq << fmt(x.x()) << fmt(x.y()) << fmt(x.z()) << YAML::EndSeq;
}

std::string valueText(const std::string& x) { return x.empty() ? "none" : "`" + x + "`"; }
std::string valueText(int x) { return std::to_string(x); }
std::string valueText(unsigned x) { return std::to_string(x); }
std::string valueText(double x) { return fmt(x); }
std::string valueText(const Vec3& x) {
  return x.x() == x.y() && x.y() == x.z() ? fmt(x.x()) + " each" : fmt(x);
}

namespace {
std::string withUnit(const std::string& type, const FieldSpec& f) {
  return f.unit.empty() ? type : type + ", " + f.unit;
}
}  // namespace

std::string rangeText(const FieldSpec& f, const std::string*) {
  if (f.nonempty) return "not empty";
  std::string t;
  for (const std::string& c : f.choices) t += (t.empty() ? "`" : ", `") + c + "`";
  return t;
}
std::string rangeText(const FieldSpec& f, const int*) { return integerRangeText<int>(f.range); }
std::string rangeText(const FieldSpec& f, const unsigned*) {
  return integerRangeText<unsigned>(f.range);
}
std::string rangeText(const FieldSpec& f, const double*) { return f.range.text(); }
std::string rangeText(const FieldSpec& f, const Vec3*) { return f.range.text(); }

std::string typeText(const FieldSpec& f, const std::string*) {
  return f.choices.empty() ? "string" : "name";
}
std::string typeText(const FieldSpec& f, const int*) { return withUnit("integer", f); }
std::string typeText(const FieldSpec& f, const unsigned*) { return withUnit("integer", f); }
std::string typeText(const FieldSpec& f, const double*) { return withUnit("number", f); }
std::string typeText(const FieldSpec& f, const Vec3*) { return withUnit("[x, y, z]", f); }

// ---------------------------------------------------------------------------------------------
// Text: flags, and the YAML keys of a program's configuration file

std::string flagOf(const FieldSpec& f) {
  std::string flag = "--" + f.key;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return flag;
}

std::string parseText(const std::string& text, std::string* out) {
  *out = text;
  return {};
}

std::string parseText(const std::string& text, int* out) {
  long long x = 0;
  std::string e = parseInteger(text, std::numeric_limits<int>::min(),
                               std::numeric_limits<int>::max(), &x);
  if (e.empty()) *out = static_cast<int>(x);
  return e;
}

std::string parseText(const std::string& text, unsigned* out) {
  std::uint64_t x = 0;
  std::string e = parseUnsigned(text, std::numeric_limits<unsigned>::max(), &x);
  if (e.empty()) *out = static_cast<unsigned>(x);
  return e;
}

std::string parseText(const std::string& text, double* out) { return parseNumber(text, out); }
std::string parseText(const std::string& text, Vec3* out) { return parseVec3(text, out); }

const char* flagType(const std::string*) { return "TEXT"; }
const char* flagType(const int*) { return "INT"; }
const char* flagType(const unsigned*) { return "INT"; }
const char* flagType(const double*) { return "NUMBER"; }
const char* flagType(const Vec3*) { return "X,Y,Z"; }

std::string yamlTexts(const YAML::Node& v, Form form, std::vector<std::string>* texts) {
  texts->clear();
  if (v.IsScalar()) {
    texts->push_back(v.Scalar());
    return {};
  }
  if (!v.IsSequence()) return "expected a value or a list of values";
  std::vector<std::string> items;
  for (const YAML::Node& i : v) {
    if (!i.IsScalar()) return "expected a list of plain values";
    items.push_back(i.Scalar());
  }
  if (form == Form::kRepeated) {
    *texts = std::move(items);
    return {};
  }
  std::string joined;
  for (const std::string& i : items) joined += (joined.empty() ? "" : ",") + i;
  texts->push_back(joined);
  return {};
}

}  // namespace mader::cli::schema
