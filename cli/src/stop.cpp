#include "mader_cli/stop.hpp"

#include <csignal>

namespace mader::cli {

namespace {
void onSignal(int) { stopFlag() = false; }
}  // namespace

std::atomic<bool>& stopFlag() {
  static std::atomic<bool> running{true};
  return running;
}

void stopOnSignals() {
  stopFlag();  // made before a signal can reach the handler
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
}

}  // namespace mader::cli
