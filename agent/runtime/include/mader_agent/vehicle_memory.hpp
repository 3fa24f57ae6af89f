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

// Keeps the memory in `path`, rewritten in place by one pwrite per update (a few microseconds;
// a temporary file renamed over it costs ~60 times more, and agents update it at every
// publication). The record is JSON padded with spaces to the longest one written, so an update
// never leaves the tail of an older one behind; a process killed with SIGKILL is killed
// between system calls, so the file always holds one whole record. Not durable across a power
// loss (no fsync): it stands for the flight controller's memory.
class VehicleMemoryWriter {
 public:
  explicit VehicleMemoryWriter(std::string path);
  ~VehicleMemoryWriter();
  VehicleMemoryWriter(const VehicleMemoryWriter&) = delete;
  VehicleMemoryWriter& operator=(const VehicleMemoryWriter&) = delete;
  // Returns an error message, empty on success.
  std::string write(const VehicleMemory& m);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  size_t longest_ = 0;
};

// One update with a writer of its own (tests, tools).
std::string writeVehicleMemory(const std::string& path, const VehicleMemory& m);
// Reads it back; nothing (and *error set) when the file is missing, unreadable or malformed
// (its trajectory is checked as a received one is: finite, increasing times, sizes), or is
// another agent's (`id`).
std::optional<VehicleMemory> readVehicleMemory(const std::string& path, int id, std::string* error);

}  // namespace mader::agent
