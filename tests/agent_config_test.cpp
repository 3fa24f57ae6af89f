// The agent's configuration: the command line (strict numbers, required flags, the mode's
// defaults), the YAML file (line-numbered errors) and validation.
#include "mader_agent/agent_config.hpp"

#include <gtest/gtest.h>

#include "mader_cli/cli.hpp"

#include <fstream>
#include <vector>

namespace mader::test {
namespace {

using agent::AgentConfig;
using agent::ParseOutcome;

ParseOutcome parse(std::vector<std::string> args, AgentConfig* c) {
  args.insert(args.begin(), "mader-agent");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return agent::parseAgentCommandLine(static_cast<int>(argv.size()), argv.data(), c);
}

TEST(AgentConfig, ReadsTheCommandLine) {
  AgentConfig c;
  const ParseOutcome p = parse({"--id", "3", "--start", "1,2,3", "--goal", "-1,-2,3", "--rate", "0.5",
                                "--mode", "robust", "--delta-dc-ms", "150", "--peers", "0,1,2",
                                "--fault", "delay=100ms,loss=0.1", "--partition", "0,1@2-4",
                                "--partition", "2@5-6", "--no-ack", "--republish-ms", "0"},
                               &c);
  ASSERT_EQ(p.kind, ParseOutcome::Kind::kRun) << p.text;
  EXPECT_EQ(c.id, 3);
  EXPECT_EQ(c.start, Vec3(1, 2, 3));
  EXPECT_EQ(c.goal, Vec3(-1, -2, 3));
  EXPECT_DOUBLE_EQ(c.rate, 0.5);
  EXPECT_TRUE(c.robust);
  EXPECT_FALSE(c.acks);
  EXPECT_DOUBLE_EQ(c.delta_dc, 0.15);
  EXPECT_DOUBLE_EQ(c.republish, 0.0);
  EXPECT_EQ(c.peers, (std::vector<int>{0, 1, 2}));
  EXPECT_DOUBLE_EQ(c.fault_in.delay_s, 0.1);
  EXPECT_DOUBLE_EQ(c.fault_in.loss, 0.1);
  ASSERT_EQ(c.partitions.size(), 2u);
  EXPECT_DOUBLE_EQ(c.partitions[1].t0, 5.0);
  // Robust mode's terminal hold unless the configuration file sets one.
  EXPECT_DOUBLE_EQ(c.planner.terminal_hold_s, agent::kRobustTerminalHold);
}

// The workspace: a flag and a YAML key, -inf / inf for unbounded faces, validated strictly.
TEST(AgentConfig, WorkspaceIsAFlagAndAKey) {
  AgentConfig c;
  EXPECT_FALSE(c.workspace.bounded(4));  // unbounded unless given
  ASSERT_EQ(parse({"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--workspace",
                   "-inf,-2,0,inf,2,3.5"},
                  &c)
                .kind,
            ParseOutcome::Kind::kRun);
  EXPECT_EQ(c.workspace.min, Vec3(-HUGE_VAL, -2, 0));
  EXPECT_EQ(c.workspace.max, Vec3(HUGE_VAL, 2, 3.5));
  EXPECT_EQ(cli::formatWorkspace(c.workspace), "-inf,-2,0,inf,2,3.5");
  AgentConfig y;
  parseAgentYaml("workspace: [-inf, -inf, 0, inf, inf, 6]\n", "w.yaml", &y);
  EXPECT_EQ(y.workspace.min.z(), 0.0);
  EXPECT_EQ(y.workspace.max.z(), 6.0);
  for (const char* bad : {"0,0,0,1,1", "0,0,1,1,1,0", "inf,0,0,1,1,1", "0,0,0,1,1,-inf",
                          "0,0,nan,1,1,1", "0,0,0,1,1,x"}) {
    AgentConfig d;
    const ParseOutcome p =
        parse({"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--workspace", bad}, &d);
    EXPECT_NE(p.kind, ParseOutcome::Kind::kRun) << bad;
    EXPECT_NE(p.text.find("workspace"), std::string::npos) << bad << ": " << p.text;
  }
}

TEST(AgentConfig, MaderModeKeepsTheRuntimeHold) {
  AgentConfig c;
  ASSERT_EQ(parse({"--id", "0", "--start", "0,0,1", "--goal", "1,0,1"}, &c).kind, ParseOutcome::Kind::kRun);
  EXPECT_FALSE(c.robust);
  EXPECT_TRUE(c.acks);
  EXPECT_DOUBLE_EQ(c.planner.terminal_hold_s, 1.5);
}

TEST(AgentConfig, RejectsBadCommandLinesWithAMessageNamingTheFlag) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--id", "3abc", "--start", "0,0,1", "--goal", "1,0,1"}, "--id"},
      {{"--id", "1", "--start", "0,0", "--goal", "1,0,1"}, "--start"},
      {{"--id", "1", "--start", "0,0,1,", "--goal", "1,0,1"}, "--start"},
      {{"--id", "1", "--start", "0,nan,1", "--goal", "1,0,1"}, "--start"},
      {{"--id", "1", "--start", "0,0,1"}, "--goal"},
      {{"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--rate", "1x"}, "--rate"},
      {{"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--rate", "0"}, "rate"},
      {{"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--mode", "fast"}, "--mode"},
      {{"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--fault", "loss=2"}, "--fault"},
      {{"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--partition", "1@5-2"}, "--partition"},
      {{"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--peers", "1,1"}, "--peers"},
      {{"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--bogus"}, "--bogus"},
      {{"--id", "-1", "--start", "0,0,1", "--goal", "1,0,1"}, "--id"},
      {{"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--delta-dc-ms", "1e9"}, "--delta-dc-ms"},
  };
  for (const auto& [args, needle] : bad) {
    AgentConfig c;
    const ParseOutcome p = parse(args, &c);
    EXPECT_EQ(p.kind, ParseOutcome::Kind::kError) << args[1];
    EXPECT_NE(p.text.find(needle), std::string::npos) << p.text;
  }
}

TEST(AgentConfig, HelpListsTheFlags) {
  AgentConfig c;
  const ParseOutcome p = parse({"--help"}, &c);
  EXPECT_EQ(p.kind, ParseOutcome::Kind::kHelp);
  for (const char* flag : {"--id", "--start", "--mode", "--fault", "--recover", "--partition"})
    EXPECT_NE(p.text.find(flag), std::string::npos) << flag;
}

TEST(AgentConfig, ReadsTheYamlKeys) {
  AgentConfig c;
  agent::parseAgentYaml("radius: 3.5\nv_max: [1, 2, 3]\nterminal_hold_s: 0.5\nbasis: bernstein\n"
                        "kappa: 0.3\nmu: 0.3\n",
                        "a.yaml", &c);
  EXPECT_DOUBLE_EQ(c.planner.radius, 3.5);
  EXPECT_EQ(c.planner.v_max, Vec3(1, 2, 3));
  EXPECT_DOUBLE_EQ(c.planner.terminal_hold_s, 0.5);
  EXPECT_TRUE(c.hold_configured);
  EXPECT_EQ(c.planner.basis, Basis::kBernstein);
  EXPECT_DOUBLE_EQ(c.kappa, 0.3);
}

TEST(AgentConfig, YamlErrorsNameTheFileLineAndKey) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"radius: 3\nwho: 1\n", "a.yaml:2: unknown key 'who'"},
      {"radius: 3\nv_max: [1, 2]\n", "a.yaml:2: v_max: expected x,y,z"},
      {"v_max: {x: 1}\n", "a.yaml:1: v_max: expected a value or a list"},
      {"mode: fast\n", "a.yaml:1: mode: expected mader or robust"},
      {"no_ack: maybe\n", "a.yaml:1: no_ack: expected true or false"},
      {"partition: [\"1@5-2\"]\n", "a.yaml:1: partition:"},
      {"alpha: fast\n", "a.yaml:1: alpha"},
      {"basis: round\n", "a.yaml:1: basis: unknown basis 'round'"},
      {"radius: [1\n", "a.yaml:"},
      {"- 1\n- 2\n", "expected a mapping"},
      {"radius: .nan\n", "a.yaml:1: radius:"},
      {"radius: 3abc\n", "a.yaml:1: radius:"},
  };
  for (const auto& [text, needle] : bad) {
    AgentConfig c;
    try {
      agent::parseAgentYaml(text, "a.yaml", &c);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }
}

TEST(AgentConfig, EverySettingIsAFlagAndAKeyAndFlagsOverrideTheFile) {
  const std::string path = ::testing::TempDir() + "agent_config_override.yaml";
  {
    std::ofstream f(path);
    f << "id: 4\nstart: [0, 0, 1]\ngoal: [2, 0, 1]\nmode: robust\nv_max: [1, 1, 1]\n"
         "radius: 3\npartition: [\"0,1@1-2\", \"2@3-4\"]\nno_ack: true\ndelta_dc_ms: 120\n";
  }
  AgentConfig c;
  const ParseOutcome p = parse({"--config", path, "--v-max", "2,2,2", "--radius", "2.5"}, &c);
  ASSERT_EQ(p.kind, ParseOutcome::Kind::kRun) << p.text;
  EXPECT_EQ(c.id, 4);
  EXPECT_EQ(c.goal, Vec3(2, 0, 1));
  EXPECT_TRUE(c.robust);
  EXPECT_FALSE(c.acks);
  EXPECT_DOUBLE_EQ(c.delta_dc, 0.12);
  EXPECT_EQ(c.partitions.size(), 2u);
  EXPECT_EQ(c.planner.v_max, Vec3(2, 2, 2));  // the flag wins over the file
  EXPECT_DOUBLE_EQ(c.planner.radius, 2.5);
  // A flag given twice keeps its last value.
  AgentConfig d;
  ASSERT_EQ(parse({"--id", "1", "--id", "2", "--start", "0,0,1", "--goal", "1,0,1"}, &d).kind,
            ParseOutcome::Kind::kRun);
  EXPECT_EQ(d.id, 2);
  // Planner keys are flags too.
  AgentConfig e;
  ASSERT_EQ(parse({"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--basis", "bspline",
                   "--terminal-hold-s", "0.7", "--mode", "robust"},
                  &e)
                .kind,
            ParseOutcome::Kind::kRun);
  EXPECT_EQ(e.planner.basis, Basis::kBSpline);
  EXPECT_DOUBLE_EQ(e.planner.terminal_hold_s, 0.7);  // set explicitly: robust mode keeps it
}

TEST(AgentConfig, TheConfigFileMustBeReadableAndIsValidated) {
  const std::string path = ::testing::TempDir() + "agent_config_test.yaml";
  {
    std::ofstream f(path);
    f << "kappa: 0.6\nmu: 0.6\n";
  }
  AgentConfig c;
  ParseOutcome p = parse({"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--config", path}, &c);
  EXPECT_EQ(p.kind, ParseOutcome::Kind::kError);
  EXPECT_NE(p.text.find("kappa + mu < 1"), std::string::npos) << p.text;
  AgentConfig d;
  p = parse({"--id", "1", "--start", "0,0,1", "--goal", "1,0,1", "--config", path + ".missing"}, &d);
  EXPECT_EQ(p.kind, ParseOutcome::Kind::kError);
  EXPECT_NE(p.text.find("cannot be read"), std::string::npos) << p.text;
}

}  // namespace
}  // namespace mader::test
