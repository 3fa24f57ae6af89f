// Strict reading of JSON: the one reader behind the run log (monitor/src/run_log.cpp) and the
// planning dumps (agent/io/src/plan_json.cpp).
//
// parse() turns text into a document with nlohmann's parser, which refuses trailing text after
// the value, the literals NaN and Infinity (writers write non-finite numbers as null), and
// numbers beyond the range of a double ("number overflow parsing '1e999'"). Duplicate keys are
// not refused: the last one read wins. Nesting is not bounded by the parser (it keeps its own
// stack, not the call stack's); what a caller reads has the depth of its types.
//
// read() then takes a value of an exact type out of a document: booleans only from true and
// false, integers only from integral numbers within the type's range, doubles only from finite
// numbers, Vec3 from 3 of them, Mat34 from 3 rows of 4, a Workspace from {min, max} with null
// for an unbounded face, arrays of a fixed size, vectors and string maps element by element. Anything else is read by
// a Reader<T> specialization the caller provides. Every failure throws Error with the path of
// the value that is wrong ("agents[2].start: expected 3 finite numbers, got an array of 2").
// Pure: no I/O.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "mader/piecewise.hpp"
#include "mader/types.hpp"

namespace mader::strict_json {

using json = nlohmann::json;

// What is wrong, and where: what() is "path: message", or the message alone at the top.
class Error : public std::runtime_error {
 public:
  Error(std::string path, std::string message);
  const char* what() const noexcept override { return text_.c_str(); }
  const std::string& path() const { return path_; }
  const std::string& message() const { return message_; }
  // The same error seen from the object that holds the value under `key`, or from the array
  // that holds it at index i.
  void prependKey(const std::string& key);
  void prependIndex(size_t i);

 private:
  void update();
  std::string path_, message_, text_;
};

// Throws Error at the value itself (an empty path, which the callers above prepend to).
[[noreturn]] void fail(const std::string& message);

// The document of `text` (one JSON value and nothing after it but white space). Throws Error
// "not valid JSON: column 23: syntax error ..." (the parser's words, without its tag; its line
// number only when the text has more than one line).
json parse(const std::string& text);

// ", got string", ", got an array of 2": what a value is, for messages.
std::string got(const json& v);
// "expected one of \"a\", \"b\", got \"c\"".
std::string expectedOneOf(const std::vector<std::string>& names, const json& v);

void requireObject(const json& v);
// Refuses (Error "KEY: unknown field") a key of object v that is not in `known`.
void onlyFields(const json& v, const std::vector<std::string>& known);

// The leaf types.
void read(const json& v, bool& out);
void read(const json& v, double& out);
void read(const json& v, std::string& out);
void read(const json& v, Vec3& out);
void read(const json& v, Mat34& out);
// {min, max}, each 3 numbers or null (an unbounded face), and valid (Workspace::validate).
// Other keys are not looked at (onlyFields refuses them where the format has none).
void read(const json& v, Workspace& out);
// An integral number within [lo, hi] (lo <= 0): *negative says whether it is in *s (< 0) or
// in *u.
void readInteger(const json& v, std::int64_t lo, std::uint64_t hi, std::int64_t* s,
                 std::uint64_t* u, bool* negative);

// A piecewise polynomial's times and coefficients agree (one more breakpoint than intervals,
// as the path "coeffs" says otherwise) and it is valid (PiecewisePolynomial::validate).
void checkPiecewise(const PiecewisePolynomial& p);

// The caller's types: specialize with `static void read(const json& v, T& out)`.
template <class T, class Enable = void>
struct Reader;

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
template <class T>
struct IsStringMap : std::false_type {};
template <class T>
struct IsStringMap<std::map<std::string, T>> : std::true_type {};

template <class T>
void read(const json& v, T& out);

// Field `key` of object j (required); errors under it are prefixed with it.
template <class T>
void field(const json& j, const char* key, T& out) {
  auto it = j.find(key);
  if (it == j.end()) throw Error(key, "missing");
  try {
    read(*it, out);
  } catch (Error& e) {
    e.prependKey(key);
    throw;
  }
}

// One of `values`, by the names name(value) gives. Throws Error "expected one of ...".
template <class E, class Values, class Name>
void readName(const json& v, const Values& values, Name&& name, E& out) {
  if (v.is_string()) {
    const std::string& s = v.get_ref<const std::string&>();
    for (const E value : values) {
      if (s == name(value)) {
        out = value;
        return;
      }
    }
  }
  std::vector<std::string> names;
  for (const E value : values) names.emplace_back(name(value));
  fail(expectedOneOf(names, v));
}

template <class T>
void read(const json& v, T& out) {
  if constexpr (std::is_integral_v<T>) {
    using L = std::numeric_limits<T>;
    std::int64_t s = 0;
    std::uint64_t u = 0;
    bool negative = false;
    readInteger(v, static_cast<std::int64_t>(L::min()), static_cast<std::uint64_t>(L::max()), &s,
                &u, &negative);
    out = negative ? static_cast<T>(s) : static_cast<T>(u);
  } else if constexpr (std::is_array_v<T>) {
    constexpr size_t n = std::extent_v<T>;
    const char* what = std::is_integral_v<std::remove_extent_t<T>> ? " integers" : " values";
    if (!v.is_array() || v.size() != n) fail("expected " + std::to_string(n) + what + got(v));
    for (size_t i = 0; i < n; ++i) {
      try {
        read(v[i], out[i]);
      } catch (Error& e) {
        e.prependIndex(i);
        throw;
      }
    }
  } else if constexpr (IsVector<T>::value) {
    if (!v.is_array()) fail("expected an array" + got(v));
    out.clear();
    out.reserve(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      try {
        read(v[i], out.emplace_back());
      } catch (Error& e) {
        e.prependIndex(i);
        throw;
      }
    }
  } else if constexpr (IsStringMap<T>::value) {
    requireObject(v);
    out.clear();
    for (auto it = v.begin(); it != v.end(); ++it) {
      try {
        read(it.value(), out[it.key()]);
      } catch (Error& e) {
        e.prependKey(it.key());
        throw;
      }
    }
  } else {
    Reader<T>::read(v, out);
  }
}

}  // namespace mader::strict_json
