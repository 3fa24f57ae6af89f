// The scenario schema's machinery is the settings tables of mader_cli/schema.hpp (shared with
// the agent's settings), seen here as mader::scenario::schema. Private to the scenario library.
#pragma once

#include "mader_cli/schema.hpp"

namespace mader::scenario::schema {
using namespace mader::cli::schema;
}  // namespace mader::scenario::schema
