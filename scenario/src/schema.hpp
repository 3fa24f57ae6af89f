// The scenario schema's machinery: a table of fields (key, type, range, default, doc) per
// struct, used to read a YAML map into the struct with line-numbered errors, to check a
// struct's values, to write it back through YAML::Emitter and to describe the format (the key
// tables of docs/scenarios.md are generated from it). Private to the scenario library.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "mader/types.hpp"

namespace mader::scenario::schema {

// ---------------------------------------------------------------------------------------------
// YAML nodes with their provenance.

// A value with the line of its key (a null value's own mark points past it) and its path in
// the file ("agents[2].start").
struct Value {
  YAML::Node node;
  int line = 0;
  std::string path;
};

// Keeps the first error: "path (line N): what".
struct Reader {
  std::string error;
  bool fail(const std::string& field, int line, const std::string& what);
};

int lineOf(const YAML::Node& n);            // 1-based; 0 when unknown
std::string at(int line);                   // " (line N)", or "" when unknown
std::string describe(const YAML::Node& n);  // "nothing", "a list", "'abc'", ...
std::string fmt(double x);                  // shortest text that reads back to x
std::string fmt(const Vec3& v);             // "[x, y, z]"

// A YAML map whose keys have been checked: scalars, unique and (after allow()) known.
class Map {
 public:
  bool open(Reader& r, const Value& v);
  bool allow(Reader& r, const std::vector<std::string>& keys) const;
  const Value* get(const std::string& key) const;
  std::string name() const { return path_.empty() ? "scenario" : path_; }
  std::string child(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  int line() const { return line_; }

 private:
  std::string path_;
  int line_ = 0;
  std::vector<std::pair<std::string, Value>> fields_;
};

// A list of at most max_size elements (an explicit `[]` is an empty list); `what` names them
// in the error.
bool openList(Reader& r, const Value& v, size_t max_size, const char* what);
Value element(const Value& list, size_t i);

// ---------------------------------------------------------------------------------------------
// Fields.

// The values a number (or each component of a vector, or an integer) may take; every number
// must also be finite.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool nonzero = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range atLeast(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
  static Range closed(double lo, double hi) { return {lo, hi}; }
  static Range nonZero() {
    Range r;
    r.nonzero = true;
    return r;
  }
  bool contains(double x) const;
  // "> 0", ">= 0", "in [0.01, 10]", "!= 0"; empty when any finite value will do.
  std::string text() const;
};

enum class Presence { kOptional, kRequired };

// Everything about a field but where it is stored.
struct FieldSpec {
  std::string key;
  Presence presence = Presence::kOptional;
  Range range;
  std::vector<std::string> choices;  // strings: the allowed values (empty: any string)
  bool nonempty = false;             // strings: must not be empty; an empty value is not written
  std::string default_text;          // documentation; empty: the value in a default T
  std::string unit;                  // "m", "s", "m/s" ...
  std::string doc;
};

template <class T>
using Slot = std::variant<std::string T::*, int T::*, unsigned T::*, double T::*, Vec3 T::*>;

template <class T>
struct Field : FieldSpec {
  Slot<T> slot;

  Field& required() {
    presence = Presence::kRequired;
    return *this;
  }
  Field& in(const Range& r) {
    range = r;
    return *this;
  }
  Field& oneOf(std::vector<std::string> c) {
    choices = std::move(c);
    return *this;
  }
  Field& nonEmpty() {
    nonempty = true;
    return *this;
  }
  Field& byDefault(std::string text) {
    default_text = std::move(text);
    return *this;
  }
};

template <class T, class V>
Field<T> field(const char* key, V T::*member, const char* unit, const char* doc) {
  Field<T> f;
  f.key = key;
  f.slot = member;
  f.unit = unit;
  f.doc = doc;
  return f;
}

template <class T>
using Table = std::vector<Field<T>>;

// One value, by type: read (with the range and choices checked, errors at v's path and line),
// checked (the message names the key: "scale must be > 0 (got 0)"), written, described.
bool readValue(Reader& r, const Value& v, const FieldSpec& f, std::string* out);
bool readValue(Reader& r, const Value& v, const FieldSpec& f, int* out);
bool readValue(Reader& r, const Value& v, const FieldSpec& f, unsigned* out);
bool readValue(Reader& r, const Value& v, const FieldSpec& f, double* out);
bool readValue(Reader& r, const Value& v, const FieldSpec& f, Vec3* out);
std::string checkValue(const FieldSpec& f, const std::string& x);
std::string checkValue(const FieldSpec& f, int x);
std::string checkValue(const FieldSpec& f, unsigned x);
std::string checkValue(const FieldSpec& f, double x);
std::string checkValue(const FieldSpec& f, const Vec3& x);
void writeValue(YAML::Emitter& out, const FieldSpec& f, const std::string& x);
void writeValue(YAML::Emitter& out, const FieldSpec& f, int x);
void writeValue(YAML::Emitter& out, const FieldSpec& f, unsigned x);
void writeValue(YAML::Emitter& out, const FieldSpec& f, double x);
void writeValue(YAML::Emitter& out, const FieldSpec& f, const Vec3& x);
std::string valueText(const std::string& x);
std::string valueText(int x);
std::string valueText(unsigned x);
std::string valueText(double x);
std::string valueText(const Vec3& x);
// The values a field may take, as documented: choices, "not empty", or its range (an integer's
// range within its type's limits).
std::string rangeText(const FieldSpec& f, const std::string*);
std::string rangeText(const FieldSpec& f, const int*);
std::string rangeText(const FieldSpec& f, const unsigned*);
std::string rangeText(const FieldSpec& f, const double*);
std::string rangeText(const FieldSpec& f, const Vec3*);
std::string typeText(const FieldSpec& f, const std::string*);
std::string typeText(const FieldSpec& f, const int*);
std::string typeText(const FieldSpec& f, const unsigned*);
std::string typeText(const FieldSpec& f, const double*);
std::string typeText(const FieldSpec& f, const Vec3*);

// ---------------------------------------------------------------------------------------------
// Tables.

// Reads the table's keys from m into *out: present ones are read and checked, missing required
// ones are an error, missing optional ones leave *out untouched.
template <class T>
bool read(Reader& r, const Map& m, const Table<T>& table, T* out) {
  for (const Field<T>& f : table) {
    const Value* v = m.get(f.key);
    if (v == nullptr) {
      if (f.presence == Presence::kRequired) {
        return r.fail(m.child(f.key), m.line(), "missing (required)");
      }
      continue;
    }
    const bool ok =
        std::visit([&](auto member) { return readValue(r, *v, f, &(out->*member)); }, f.slot);
    if (!ok) return false;
  }
  return true;
}

// The first value of x outside its field's range or choices ("v_max must be > 0 on every axis
// (got [1, -1, 1])"); empty when all are valid.
template <class T>
std::string check(const Table<T>& table, const T& x) {
  for (const Field<T>& f : table) {
    std::string e = std::visit([&](auto member) { return checkValue(f, x.*member); }, f.slot);
    if (!e.empty()) return e;
  }
  return {};
}

// Writes every field of x as key: value into the map being emitted (an empty string of a
// nonempty field is left out: it means absent).
template <class T>
void write(YAML::Emitter& out, const Table<T>& table, const T& x) {
  for (const Field<T>& f : table) {
    std::visit(
        [&](auto member) {
          const auto& value = x.*member;
          if constexpr (std::is_same_v<std::decay_t<decltype(value)>, std::string>) {
            if (f.nonempty && value.empty()) return;
          }
          out << YAML::Key << f.key << YAML::Value;
          writeValue(out, f, value);
        },
        f.slot);
  }
}

template <class T>
void addKeys(const Table<T>& table, std::vector<std::string>* keys) {
  for (const Field<T>& f : table) keys->push_back(f.key);
}
template <class T>
std::vector<std::string> keysOf(const Table<T>& table) {
  std::vector<std::string> keys;
  addKeys(table, &keys);
  return keys;
}

// One markdown row per field: | `prefix.key` | type | range | default | doc |. A non-empty
// default_override replaces every optional field's default (e.g. "from `defaults`");
// doc_prefix goes before each doc (e.g. "trefoil: ").
template <class T>
void describe(const Table<T>& table, const std::string& prefix, std::string* md,
              const std::string& default_override = {}, const std::string& doc_prefix = {}) {
  const T defaults{};
  for (const Field<T>& f : table) {
    std::visit(
        [&](auto member) {
          const auto& d = defaults.*member;
          std::string def = "required";
          if (f.presence == Presence::kOptional) {
            def = !default_override.empty() ? default_override
                  : !f.default_text.empty() ? f.default_text
                                            : valueText(d);
          }
          *md += "| `" + prefix + f.key + "` | " + typeText(f, &d) + " | " + rangeText(f, &d) +
                 " | " + def + " | " + doc_prefix + f.doc + " |\n";
        },
        f.slot);
  }
}

}  // namespace mader::scenario::schema
