#include "mader_sim/id_list.hpp"

#include <algorithm>
#include <cmath>

#include "mader/parse.hpp"

namespace mader::sim {

std::string parseIdList(const std::string& text, std::vector<int>* out) {
  std::vector<int> ids;
  size_t b = 0;
  while (b <= text.size()) {
    const size_t e = std::min(text.find(',', b), text.size());
    const std::string item = trimmed(std::string_view(text).substr(b, e - b));
    double v = 0.0;
    if (parseNumber(item, &v) != NumberStatus::kOk || v != std::floor(v) || v < 0 || v >= 1e6)
      return "'" + text + "': bad agent id '" + item + "'";
    ids.push_back(static_cast<int>(v));
    b = e + 1;
  }
  std::sort(ids.begin(), ids.end());
  if (std::adjacent_find(ids.begin(), ids.end()) != ids.end())
    return "'" + text + "': an agent id is given twice";
  *out = std::move(ids);
  return {};
}

}  // namespace mader::sim
