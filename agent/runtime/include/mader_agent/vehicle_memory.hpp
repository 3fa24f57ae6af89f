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

#include "mader/samples.hpp"

namespace mader::agent {

struct VehicleMemory {
  TrajectorySample committed;  // the last committed trajectory (what the vehicle flies)
  uint64_t last_seq = 0;         // the last seq published (candidates included)
};

// Keeps the memory in two slots, `path` and `path`.1, written in turn, each rewritten in place
// by one pwrite per update (a few microseconds; a temporary file renamed over it costs ~10
// times more, and agents update it at every publication). A record is JSON padded with spaces
// to the longest one its slot held, so it never leaves the tail of an older one behind. A
// write that a SIGKILL cuts short (Linux stops a multi-page write when a fatal signal is
// pending) spoils only the slot being written: the other holds the record before it, and the
// reader takes the newest valid one. Not durable across a power loss (no fsync): it stands for
// the flight controller's memory.
class VehicleMemoryWriter {
 public:
  // `fresh`: a process that does not recover empties both slots first (a memory left by an
  // earlier run must not be taken for this one's); a recovering one keeps them.
  explicit VehicleMemoryWriter(std::string path, bool fresh = true);
  ~VehicleMemoryWriter();
  VehicleMemoryWriter(const VehicleMemoryWriter&) = delete;
  VehicleMemoryWriter& operator=(const VehicleMemoryWriter&) = delete;
  // Returns an error message, empty on success.
  std::string write(const VehicleMemory& m);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_[2] = {-1, -1};
  size_t longest_[2] = {0, 0};
  int next_ = 0;  // the slot the next record goes to
};

// One update with a writer of its own (tests, tools).
std::string writeVehicleMemory(const std::string& path, const VehicleMemory& m);
// Reads it back: the valid record of the two slots with the highest last seq; nothing (and
// *error set, with both slots' reasons) when neither is valid: missing, unreadable, malformed
// (the trajectory is checked as a received one is: finite, increasing times, sizes), or
// another agent's (`id`).
std::optional<VehicleMemory> readVehicleMemory(const std::string& path, int id, std::string* error);

}  // namespace mader::agent
