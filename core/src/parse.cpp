#include "mader/parse.hpp"

#include <charconv>
#include <cmath>

namespace mader {

NumberStatus parseNumber(std::string_view text, double* out) {
  double x = 0.0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, x);
  if (text.empty() || r.ptr != end || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range))
    return NumberStatus::kNotANumber;
  if (r.ec == std::errc::result_out_of_range || !std::isfinite(x)) return NumberStatus::kNotFinite;
  *out = x;
  return NumberStatus::kOk;
}

std::string trimmed(std::string_view text) {
  const size_t b = text.find_first_not_of(" \t\n\r");
  if (b == std::string_view::npos) return {};
  const size_t e = text.find_last_not_of(" \t\n\r");
  return std::string(text.substr(b, e - b + 1));
}

}  // namespace mader
