// Settings tables: a table of fields (key, type, range, default, doc) per struct, used to read
// a YAML map into the struct with line-numbered errors, to check a struct's values, to write it
// back through YAML::Emitter and to describe the format (the key tables of docs/scenarios.md are
// generated from it): the scenario files' schema. The same table gives a program's flags and
// the keys of its configuration file, each set from its text (setText): the agent's settings
// (agent_config.cpp).
#pragma once

#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>

#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "mader/types.hpp"

namespace mader::cli::schema {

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

// How a field is given as a flag: --key VALUE (the last one counts), a switch without a value,
// or --key VALUE any number of times (each value applied, in order).
enum class Form { kValue, kSwitch, kRepeated };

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
  Form form = Form::kValue;
  std::string type_name;  // the flag's value in --help; empty: by the field's type
};

// The flag of a field: --key, with '-' for '_'.
std::string flagOf(const FieldSpec& f);

// A field stored by a parser of its own from its text (a flag's value, a YAML scalar's text):
// `set` returns an error, or "" when it took the text. For settings that are not one member of
// the struct (a nested one, one with a unit to convert, one that marks itself given).
template <class T>
struct TextSlot {
  std::function<std::string(const std::string&, T*)> set;
};

template <class T>
using Slot = std::variant<std::string T::*, int T::*, unsigned T::*, double T::*, Vec3 T::*,
                          TextSlot<T>>;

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

// A field set from text by `set` (TextSlot); `type_name` shows in --help.
template <class T>
Field<T> textField(std::string key, std::string doc,
                   std::function<std::string(const std::string&, T*)> set,
                   std::string type_name = "TEXT", Form form = Form::kValue) {
  Field<T> f;
  f.key = std::move(key);
  f.doc = std::move(doc);
  f.slot = TextSlot<T>{std::move(set)};
  f.type_name = std::move(type_name);
  f.form = form;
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
// A value from its text, by the strict parsers of cli.hpp (an integer within its type; x,y,z);
// a string as it is. Ranges and choices are not checked here (check() does).
std::string parseText(const std::string& text, std::string* out);
std::string parseText(const std::string& text, int* out);
std::string parseText(const std::string& text, unsigned* out);
std::string parseText(const std::string& text, double* out);
std::string parseText(const std::string& text, Vec3* out);
// The flag's value as --help shows it: NUMBER, INT, X,Y,Z or TEXT.
const char* flagType(const std::string*);
const char* flagType(const int*);
const char* flagType(const unsigned*);
const char* flagType(const double*);
const char* flagType(const Vec3*);

// The texts a YAML value gives a field set from text: a scalar's text; a sequence's items
// joined by commas (x, y, z; ids), or for a repeated field each item on its own. Returns an
// error, or "" when *texts holds them.
std::string yamlTexts(const YAML::Node& v, Form form, std::vector<std::string>* texts);

// ---------------------------------------------------------------------------------------------
// Tables.

template <class S>
inline constexpr bool kIsText = false;
template <class T>
inline constexpr bool kIsText<TextSlot<T>> = true;
// Whether the slot S (as std::visit hands it) is a TextSlot.
template <class S>
inline constexpr bool isText() {
  return kIsText<std::decay_t<S>>;
}

// A field set from text, read from a YAML value (yamlTexts), errors at v's path and line.
template <class T>
bool readText(Reader& r, const Value& v, const FieldSpec& f, const TextSlot<T>& slot, T* out) {
  std::vector<std::string> texts;
  std::string e = yamlTexts(v.node, f.form, &texts);
  for (size_t i = 0; e.empty() && i < texts.size(); ++i) e = slot.set(texts[i], out);
  return e.empty() || r.fail(v.path, v.line, e);
}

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
    const bool ok = std::visit(
        [&](const auto& slot) {
          if constexpr (isText<decltype(slot)>()) {
            return readText(r, *v, f, slot, out);
          } else {
            return readValue(r, *v, f, &(out->*slot));
          }
        },
        f.slot);
    if (!ok) return false;
  }
  return true;
}

// Sets field f of *out from text (a flag's value, a YAML scalar's text): parseText, or the
// TextSlot's own parser. Returns an error, or "" when it took the text.
template <class T>
std::string setText(const Field<T>& f, const std::string& text, T* out) {
  return std::visit(
      [&](const auto& slot) -> std::string {
        if constexpr (isText<decltype(slot)>()) {
          return slot.set(text, out);
        } else {
          return parseText(text, &(out->*slot));
        }
      },
      f.slot);
}

// The field of the table with this key, or null.
template <class T>
const Field<T>* find(const Table<T>& table, const std::string& key) {
  for (const Field<T>& f : table) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

// The value of the field's flag as --help shows it: its type_name, else by its type.
template <class T>
std::string flagTypeOf(const Field<T>& f) {
  if (!f.type_name.empty()) return f.type_name;
  return std::visit(
      [](const auto& slot) -> std::string {
        if constexpr (isText<decltype(slot)>()) {
          return "TEXT";
        } else {
          using V = std::decay_t<decltype(std::declval<T&>().*slot)>;
          return flagType(static_cast<const V*>(nullptr));
        }
      },
      f.slot);
}

// The first value of x outside its field's range or choices ("v_max must be > 0 on every axis
// (got [1, -1, 1])"); empty when all are valid. A field set from text is its parser's to check.
template <class T>
std::string check(const Table<T>& table, const T& x) {
  for (const Field<T>& f : table) {
    std::string e = std::visit(
        [&](const auto& slot) -> std::string {
          if constexpr (isText<decltype(slot)>()) {
            return {};
          } else {
            return checkValue(f, x.*slot);
          }
        },
        f.slot);
    if (!e.empty()) return e;
  }
  return {};
}

// Writes every field of x as key: value into the map being emitted (an empty string of a
// nonempty field is left out: it means absent; a field set from text has no value to write).
template <class T>
void write(YAML::Emitter& out, const Table<T>& table, const T& x) {
  for (const Field<T>& f : table) {
    std::visit(
        [&](const auto& slot) {
          if constexpr (!isText<decltype(slot)>()) {
            const auto& value = x.*slot;
            if constexpr (std::is_same_v<std::decay_t<decltype(value)>, std::string>) {
              if (f.nonempty && value.empty()) return;
            }
            out << YAML::Key << f.key << YAML::Value;
            writeValue(out, f, value);
          }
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
// doc_prefix goes before each doc (e.g. "trefoil: "). A field set from text shows its
// type_name and default_text.
template <class T>
void describe(const Table<T>& table, const std::string& prefix, std::string* md,
              const std::string& default_override = {}, const std::string& doc_prefix = {}) {
  const T defaults{};
  for (const Field<T>& f : table) {
    std::string type = f.type_name, range, def = "required";
    std::visit(
        [&](const auto& slot) {
          if constexpr (!isText<decltype(slot)>()) {
            const auto& d = defaults.*slot;
            type = typeText(f, &d);
            range = rangeText(f, &d);
            if (f.presence == Presence::kOptional) {
              def = !default_override.empty() ? default_override
                    : !f.default_text.empty() ? f.default_text
                                              : valueText(d);
            }
          } else if (f.presence == Presence::kOptional) {
            def = !default_override.empty() ? default_override : f.default_text;
          }
        },
        f.slot);
    *md += "| `" + prefix + f.key + "` | " + type + " | " + range + " | " + def + " | " +
           doc_prefix + f.doc + " |\n";
  }
}

// The table's fields as flags of `app` (flagOf; type and help from the field), the texts given
// collected into (*given)[i] for field i, to be applied by the caller (setText) once the
// command line is parsed: a switch adds "", a value flag keeps its last value, a repeated one
// all of them.
template <class T>
void addFlags(CLI::App& app, const Table<T>& table, std::vector<std::vector<std::string>>* given) {
  given->assign(table.size(), {});
  for (size_t i = 0; i < table.size(); ++i) {
    const Field<T>& f = table[i];
    std::vector<std::string>* texts = &(*given)[i];
    if (f.form == Form::kSwitch) {
      app.add_flag_callback(flagOf(f), [texts] { texts->push_back(""); }, f.doc);
    } else {
      // One value per occurrence; a setting given twice keeps the last, a repeated one all.
      app.add_option(flagOf(f), *texts, f.doc)
          ->type_name(flagTypeOf(f))
          ->expected(1)
          ->multi_option_policy(f.form == Form::kRepeated ? CLI::MultiOptionPolicy::TakeAll
                                                          : CLI::MultiOptionPolicy::TakeLast);
    }
  }
}

}  // namespace mader::cli::schema
