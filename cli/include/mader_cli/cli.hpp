// Command lines: CLI11 with strict value parsers shared by every program.
//
//   CLI::App app{"what the program does", "mader-goal"};
//   cli::addInteger(app, "--id", &id, "agent id")->required();
//   cli::addVec3(app, "--goal", &goal, "new terminal goal x,y,z (m)")->required();
//   if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
//
// Numbers are decimal and must be the whole argument: "3abc", "", "0x10", "1e999", "nan" and
// "inf" are errors, and so is an integer outside its type ("-1" for an unsigned). The error
// names the flag: "mader-goal: --id: expected an integer, got '3abc'". A flag given twice keeps
// its last value (as the hand-written parsers before did).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "mader/types.hpp"

namespace mader::cli {

// The parsers: an error text (empty on success); *out is untouched on error.
std::string parseNumber(const std::string& text, double* out);  // finite, decimal
std::string parseInteger(const std::string& text, long long lo, long long hi, long long* out);
std::string parseUnsigned(const std::string& text, std::uint64_t hi, std::uint64_t* out);
std::string parseVec3(const std::string& text, Vec3* out);  // "x,y,z", 3 finite numbers
// A workspace box "xmin,ymin,zmin,xmax,ymax,zmax": finite numbers, or -inf (a min) and inf (a
// max) for an unbounded face; validated (Workspace::validate).
std::string parseWorkspace(const std::string& text, Workspace* out);
// The text parseWorkspace reads back to the same box (numbers in their shortest exact form).
std::string formatWorkspace(const Workspace& w);
std::string parseIdList(const std::string& text, std::vector<int>* out);  // "0,1,5" (sim::parseIdList); "" = none
// "a,b,c" split at commas; an empty text is an empty list, an empty item is kept.
std::vector<std::string> splitList(const std::string& text);

// Options whose value is parsed by the parsers above; the help shows the default (the value
// *out has when the option is added).
CLI::Option* addNumber(CLI::App& app, const std::string& name, double* out,
                       const std::string& help);
CLI::Option* addVec3(CLI::App& app, const std::string& name, Vec3* out, const std::string& help);
CLI::Option* addIdList(CLI::App& app, const std::string& name, std::vector<int>* out,
                       const std::string& help);
// Comma-separated names (suites, kinds ...): apply gets the items (splitList) and returns an
// error text, empty when it took them.
CLI::Option* addNameList(CLI::App& app, const std::string& name,
                         std::function<std::string(const std::vector<std::string>&)> apply,
                         const std::string& default_text, const std::string& help);

namespace detail {
CLI::Option* addSigned(CLI::App& app, const std::string& name, long long lo, long long hi,
                       std::function<void(long long)> set, const std::string& default_text,
                       const std::string& help);
CLI::Option* addUnsigned(CLI::App& app, const std::string& name, std::uint64_t hi,
                         std::function<void(std::uint64_t)> set, const std::string& default_text,
                         const std::string& help);
}  // namespace detail

// An integer of type I, with I's range.
template <class I>
CLI::Option* addInteger(CLI::App& app, const std::string& name, I* out, const std::string& help) {
  static_assert(std::is_integral_v<I>, "addInteger needs an integer type");
  if constexpr (std::is_signed_v<I>) {
    return detail::addSigned(
        app, name, std::numeric_limits<I>::min(), std::numeric_limits<I>::max(),
        [out](long long x) { *out = static_cast<I>(x); }, std::to_string(*out), help);
  } else {
    return detail::addUnsigned(
        app, name, std::numeric_limits<I>::max(),
        [out](std::uint64_t x) { *out = static_cast<I>(x); }, std::to_string(*out), help);
  }
}

// Parses the command line. Returns -1 when the program should go on, or the exit code it
// should return at once: 0 after --help (printed to stdout), 2 after a bad command line (the
// message, prefixed with the program's name, and a pointer to --help on stderr).
int parse(CLI::App& app, int argc, char** argv);

// For errors found after parsing (a combination of flags, a range): prints "NAME: message" and
// the pointer to --help on stderr and returns 2.
int usageError(const CLI::App& app, const std::string& message);

}  // namespace mader::cli
