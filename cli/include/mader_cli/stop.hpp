// How every long-running program stops: SIGINT and SIGTERM clear one flag that its loops read
// (and then it ends them cleanly: writers closed, the run log and report written).
#pragma once

#include <atomic>

namespace mader::cli {

// The flag: true until SIGINT or SIGTERM arrived (once stopOnSignals() has been called).
std::atomic<bool>& stopFlag();

// Installs the handlers of SIGINT and SIGTERM that clear stopFlag().
void stopOnSignals();

}  // namespace mader::cli
