#include "mader_cli/cli.hpp"

#include "mader/parse.hpp"
#include "mader_sim/id_list.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <system_error>

namespace mader::cli {
namespace {

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string shortest(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, r.ptr);
}

// An option that takes one value (the last one when given more than once) and hands it to
// `take`, which returns an error text; the error becomes "NAME: error".
CLI::Option* addParsed(CLI::App& app, const std::string& name,
                       std::function<std::string(const std::string&)> take,
                       const std::string& type_name, const std::string& default_text,
                       const std::string& help) {
  CLI::Option* o = app.add_option(
      name,
      [name, take](const CLI::results_t& r) {
        if (r.empty()) throw CLI::ValidationError(name, "a value is required");
        if (std::string e = take(r.back()); !e.empty()) throw CLI::ValidationError(name, e);
        return true;
      },
      help);
  o->type_name(type_name)->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  if (!default_text.empty()) o->default_str(default_text);
  return o;
}

}  // namespace

std::string parseNumber(const std::string& text, double* out) {
  switch (mader::parseNumber(text, out)) {
    case NumberStatus::kOk: return {};
    case NumberStatus::kNotANumber: return "expected a number, got " + quoted(text);
    case NumberStatus::kNotFinite: return "expected a finite number, got " + quoted(text);
  }
  return "expected a number, got " + quoted(text);
}

std::string parseInteger(const std::string& text, long long lo, long long hi, long long* out) {
  long long x = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, x);
  if (text.empty() || r.ptr != end ||
      (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
    return "expected an integer, got " + quoted(text);
  }
  if (r.ec == std::errc::result_out_of_range || x < lo || x > hi) {
    return "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
           quoted(text);
  }
  *out = x;
  return {};
}

std::string parseUnsigned(const std::string& text, std::uint64_t hi, std::uint64_t* out) {
  std::uint64_t x = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, x);
  if (text.empty() || r.ptr != end ||
      (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
    return "expected an integer >= 0, got " + quoted(text);
  }
  if (r.ec == std::errc::result_out_of_range || x > hi) {
    return "must be an integer in [0, " + std::to_string(hi) + "], got " + quoted(text);
  }
  *out = x;
  return {};
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  if (text.empty()) return items;
  size_t from = 0;
  while (true) {
    const size_t comma = text.find(',', from);
    items.push_back(
        text.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  return items;
}

std::string parseVec3(const std::string& text, Vec3* out) {
  const std::vector<std::string> items = splitList(text);
  if (items.size() != 3) {
    return "expected x,y,z (3 numbers separated by commas), got " + quoted(text);
  }
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    if (!parseNumber(items[static_cast<size_t>(k)], &v[k]).empty()) {
      return "expected x,y,z (3 finite numbers separated by commas), got " + quoted(text);
    }
  }
  *out = v;
  return {};
}

std::string parseWorkspace(const std::string& text, Workspace* out) {
  const std::vector<std::string> items = splitList(text);
  const std::string expected =
      "expected xmin,ymin,zmin,xmax,ymax,zmax (6 numbers, -inf / inf for an unbounded face), got " +
      quoted(text);
  if (items.size() != 6) return expected;
  Workspace w;
  for (int i = 0; i < 6; ++i) {
    const std::string& item = items[static_cast<size_t>(i)];
    double& x = i < 3 ? w.min[i] : w.max[i - 3];
    if (item == "-inf" && i < 3) {
      x = -std::numeric_limits<double>::infinity();
    } else if (item == "inf" && i >= 3) {
      x = std::numeric_limits<double>::infinity();
    } else if (!parseNumber(item, &x).empty()) {
      return expected;
    }
  }
  if (std::string e = w.validate(); !e.empty()) return e;
  *out = w;
  return {};
}

std::string formatWorkspace(const Workspace& w) {
  std::string s;
  for (int i = 0; i < 6; ++i) {
    const double x = i < 3 ? w.min[i] : w.max[i - 3];
    char buf[40];
    if (std::isinf(x)) {
      std::snprintf(buf, sizeof buf, "%s", x < 0 ? "-inf" : "inf");
    } else {
      for (int prec = 1; prec <= 17; ++prec) {  // shortest text that reads back exactly
        std::snprintf(buf, sizeof buf, "%.*g", prec, x);
        if (std::strtod(buf, nullptr) == x) break;
      }
    }
    s += (i == 0 ? "" : ",") + std::string(buf);
  }
  return s;
}

std::string parseIdList(const std::string& text, std::vector<int>* out) {
  // The one id-list grammar of the project (sim::parseIdList: ids in [0, 1000000), each once);
  // here the empty text is the empty list.
  if (splitList(text).empty()) {
    out->clear();
    return {};
  }
  std::vector<int> ids;
  const std::string e = sim::parseIdList(text, &ids);
  if (!e.empty()) return e;
  *out = std::move(ids);
  return {};
}

CLI::Option* addNumber(CLI::App& app, const std::string& name, double* out,
                       const std::string& help) {
  return addParsed(
      app, name, [out](const std::string& s) { return parseNumber(s, out); }, "NUMBER",
      shortest(*out), help);
}

CLI::Option* addVec3(CLI::App& app, const std::string& name, Vec3* out, const std::string& help) {
  return addParsed(
      app, name, [out](const std::string& s) { return parseVec3(s, out); }, "X,Y,Z", "", help);
}

CLI::Option* addIdList(CLI::App& app, const std::string& name, std::vector<int>* out,
                       const std::string& help) {
  std::string def;
  for (int id : *out) def += (def.empty() ? "" : ",") + std::to_string(id);
  return addParsed(
      app, name, [out](const std::string& s) { return parseIdList(s, out); }, "IDS", def, help);
}

CLI::Option* addNameList(CLI::App& app, const std::string& name,
                         std::function<std::string(const std::vector<std::string>&)> apply,
                         const std::string& default_text, const std::string& help) {
  return addParsed(
      app, name, [apply](const std::string& s) { return apply(splitList(s)); }, "A,B,...",
      default_text, help);
}

namespace detail {

CLI::Option* addSigned(CLI::App& app, const std::string& name, long long lo, long long hi,
                       std::function<void(long long)> set, const std::string& default_text,
                       const std::string& help) {
  return addParsed(
      app, name,
      [lo, hi, set](const std::string& s) {
        long long x = 0;
        std::string e = parseInteger(s, lo, hi, &x);
        if (e.empty()) set(x);
        return e;
      },
      "INT", default_text, help);
}

CLI::Option* addUnsigned(CLI::App& app, const std::string& name, std::uint64_t hi,
                         std::function<void(std::uint64_t)> set, const std::string& default_text,
                         const std::string& help) {
  return addParsed(
      app, name,
      [hi, set](const std::string& s) {
        std::uint64_t x = 0;
        std::string e = parseUnsigned(s, hi, &x);
        if (e.empty()) set(x);
        return e;
      },
      "UINT", default_text, help);
}

}  // namespace detail

int parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    // CLI11 checks required flags before unknown ones; an unknown flag (often a typo of a
    // required one) is the more useful message.
    const std::vector<std::string> unknown = app.remaining();
    if (!unknown.empty()) {
      std::string list;
      for (const std::string& u : unknown) list += (list.empty() ? "" : " ") + u;
      return usageError(
          app,
          std::string(unknown.size() == 1 ? "unknown argument: " : "unknown arguments: ") + list);
    }
    return usageError(app, e.what());
  }
  return -1;
}

int usageError(const CLI::App& app, const std::string& message) {
  std::cerr << app.get_name() << ": " << message << "\n"
            << "run '" << app.get_name() << " --help' for the flags\n";
  return 2;
}

}  // namespace mader::cli
