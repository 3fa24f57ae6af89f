// mader-agent: one agent as its own process. Reads its configuration (AgentConfig), opens its
// DDS topics (DdsTransport) and runs the agent (AgentNode) with the MADER planner until SIGINT
// or SIGTERM. The decisions are in agent/runtime (docs/design.md, "The agent process").
#include <signal.h>

#include <atomic>
#include <iostream>

#include "dds_transport.hpp"
#include "mader/planner.hpp"
#include "mader_agent/agent_config.hpp"
#include "mader_agent/agent_node.hpp"
#include "mader_sim/clock.hpp"
#include "mader_cli/stop.hpp"

namespace {
std::atomic<bool>& g_running = mader::cli::stopFlag();
}  // namespace

int main(int argc, char** argv) {
  using namespace mader;
  agent::AgentConfig c;
  const agent::ParseOutcome p = agent::parseAgentCommandLine(argc, argv, &c);
  if (p.kind == agent::ParseOutcome::Kind::kHelp) {
    std::cout << p.text;
    return 0;
  }
  if (p.kind == agent::ParseOutcome::Kind::kError) {
    std::cerr << "mader-agent: " << p.text << "\nrun 'mader-agent --help' for the flags\n";
    return 2;
  }
  if (c.epoch == 0.0) c.epoch = sim::SimClock::realtimeNow();
  mader::cli::stopOnSignals();
  try {
    agent::SimulationClock clock(c.epoch, c.rate, c.clock_offset);
    dds::Security security;
    if (!c.security_dir.empty()) security = {c.security_dir, dds::agentIdentity(c.id)};
    agent::DdsTransport transport(c.domain, security);
    Planner planner(c.planner);
    agent::AgentNode node(c, &transport, &clock,
                          [&](const PlanRequest& r) { return planner.plan(r); }, &g_running);
    return node.run(std::cerr);
  } catch (const std::exception& ex) {
    std::cerr << "mader-agent " << c.id << ": " << ex.what() << "\n";
    return 1;
  }
}
