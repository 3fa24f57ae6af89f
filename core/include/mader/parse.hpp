// The project's one strict number grammar: the whole text must be the number, so "3abc", " 1"
// and "" are errors, not 3, 1 and 0.
#pragma once

#include <string>
#include <string_view>

namespace mader {

enum class NumberStatus {
  kOk,          // *out holds the number
  kNotANumber,  // not a decimal number, or not the whole text (*out untouched)
  kNotFinite,   // "nan", "inf" or a number beyond the range of double (*out untouched)
};

// A decimal number that is the whole of `text`, in std::from_chars's general format: an
// optional '-', digits with an optional point and an optional exponent ("1e3", "1.", ".5");
// no '+', no spaces, no hexadecimal ("0x10" is not a number).
NumberStatus parseNumber(std::string_view text, double* out);

// `text` without the spaces, tabs and line ends around it.
std::string trimmed(std::string_view text);

}  // namespace mader
