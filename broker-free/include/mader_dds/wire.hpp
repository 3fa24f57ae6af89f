// The one place where wire types (generated from idl/mader_msgs.idl) and core types
// (mader/samples.hpp) meet. Every received sample is validated here; a bad one is rejected with
// a reason and counted, never used.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mader/samples.hpp"
#include "mader_msgs.h"

namespace mader::dds {

// Encoding keeps its own buffers: the returned wire struct points into them and stays valid
// until the next call.
class TrajectoryEncoder {
 public:
  const mader_msgs_Trajectory& encode(const TrajectorySample& m);

 private:
  mader_msgs_Trajectory wire_{};
  std::vector<double> times_, coeffs_;
};

// Decodes and checks (checkTrajectory, and a known kind).
Reject decode(const mader_msgs_Trajectory& w, TrajectorySample* out);

// Secure mode (docs/security.md): a writer's DDS partition names the identity that holds it, and
// the permissions (signed by the project CA) let an identity publish in its own partition only.
// So the sample of agent 7 is the one whose writer publishes in "agent7", a dynamic obstacle's
// one whose writer publishes in "obstacles".
inline constexpr const char* kObstaclesIdentity = "obstacles";  // mader-obstacles
inline constexpr const char* kGoalIdentity = "goal";            // mader-goal
inline constexpr const char* kMonitorIdentity = "monitor";      // mader-monitor
inline constexpr const char* kHostileIdentity = "hostile";      // mader-hostile's own
std::string agentIdentity(int id);  // "agent7"
std::string originPartition(TrajectoryKind kind, int id);
// The agent whose partition this is ("agent7": 7), -1 for any other (std::nullopt included).
int agentOfPartition(const std::optional<std::string>& partition);
// kNone when the partition is exactly `identity`'s, kForged otherwise.
Reject checkFrom(const std::optional<std::string>& partition, const char* identity);
// kNone when a sample claiming (kind, id) may come from a writer in `partition` (std::nullopt:
// a writer no longer known, or in several partitions), kForged otherwise.
Reject checkOrigin(const std::optional<std::string>& partition, TrajectoryKind kind, int id);

mader_msgs_AgentState encode(const StateSample& m);
Reject decode(const mader_msgs_AgentState& w, StateSample* out);
mader_msgs_Goal encode(const GoalSample& m);
Reject decode(const mader_msgs_Goal& w, GoalSample* out);
mader_msgs_Ack encode(const AckSample& m);
// Ids out of range, an acknowledgement of oneself and seq 0 (never published) are kBadId.
Reject decode(const mader_msgs_Ack& w, AckSample* out);

struct StatsMsg : IterationFigures {
  uint8_t outcome = 0;
  uint8_t mode = 0;  // 0 mader, 1 robust
};
mader_msgs_PlannerStats encode(const StatsMsg& m);
Reject decode(const mader_msgs_PlannerStats& w, StatsMsg* out);
const char* outcomeName(uint8_t outcome);

}  // namespace mader::dds
