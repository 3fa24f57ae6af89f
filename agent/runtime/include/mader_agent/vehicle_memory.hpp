// The vehicle's memory of what it flies: the agent's last committed trajectory and the last seq
// it published, kept in a file that outlives the agent's process (on a real vehicle, the
// flight controller holds the trajectory it tracks). A restarted agent reads it first: the
// others may not hold the last commit (its message lost, the sender killed before a
// republished copy went out), and resuming from an older one would make the vehicle jump
// (docs/faults-design.md, "Crashes and restarts").
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "mader_dds/wire.hpp"

namespace mader::agent {

struct VehicleMemory {
  dds::TrajectoryMsg committed;  // the last committed trajectory (what the vehicle flies)
  uint64_t last_seq = 0;         // the last seq published (candidates included)
};

// Writes the memory to `path` atomically (a temporary file in the same folder, renamed over
// it). Returns an error message, empty on success.
std::string writeVehicleMemory(const std::string& path, const VehicleMemory& m);
// Reads it back; nothing (and *error set) when the file is missing, unreadable or malformed
// (its trajectory is checked as a received one is: finite, increasing times, sizes), or is
// another agent's (`id`).
std::optional<VehicleMemory> readVehicleMemory(const std::string& path, int id, std::string* error);

}  // namespace mader::agent
