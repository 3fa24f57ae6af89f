// The project's one id-list grammar (agent ids on command lines, in partitions and in the
// scenario's peer lists).
#pragma once

#include <string>
#include <vector>

namespace mader::sim {

// "0,1,2": agent ids, integers in [0, 1000000), at least one, each at most once; sorted into
// *out. Returns empty on success, else what is wrong (naming `text`), and *out is untouched.
std::string parseIdList(const std::string& text, std::vector<int>* out);

}  // namespace mader::sim
