#include "mader_agent/vehicle_memory.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace mader::agent {

namespace {
constexpr const char* kSchema = "mader-vehicle-memory";
constexpr int kVersion = 1;
}  // namespace

namespace {
std::string recordOf(const VehicleMemory& m) {
  const TrajectorySample& c = m.committed;
  nlohmann::json j;
  j["schema"] = kSchema;
  j["version"] = kVersion;
  j["id"] = m.committed.id;
  j["last_seq"] = m.last_seq;
  j["seq"] = m.committed.seq;
  j["stamp"] = m.committed.stamp;
  j["half_extent"] = {c.half_extent[0], c.half_extent[1], c.half_extent[2]};
  j["times"] = c.traj.times;
  j["coeffs"] = flatCoeffs(c.traj);
  return j.dump();
}
}  // namespace

namespace {
std::string slotPath(const std::string& path, int slot) { return slot == 0 ? path : path + ".1"; }
}  // namespace

VehicleMemoryWriter::VehicleMemoryWriter(std::string path, bool fresh) : path_(std::move(path)) {
  if (!fresh) return;
  for (int k = 0; k < 2; ++k) {
    fd_[k] = ::open(slotPath(path_, k).c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  }
}

VehicleMemoryWriter::~VehicleMemoryWriter() {
  for (int fd : fd_)
    if (fd >= 0) ::close(fd);
}

std::string VehicleMemoryWriter::write(const VehicleMemory& m) {
  const int k = next_;
  const std::string p = slotPath(path_, k);
  if (fd_[k] < 0) {
    // Not truncated: a kill right after the open must not empty a slot; the padding covers
    // what an older, longer record left.
    fd_[k] = ::open(p.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd_[k] < 0) return "cannot open " + p + ": " + std::strerror(errno);
    struct stat st {};
    if (::fstat(fd_[k], &st) == 0) longest_[k] = static_cast<size_t>(st.st_size);
  }
  std::string rec = recordOf(m);
  rec.push_back('\n');
  if (rec.size() < longest_[k]) rec.append(longest_[k] - rec.size(), ' ');
  longest_[k] = rec.size();
  const ssize_t n = ::pwrite(fd_[k], rec.data(), rec.size(), 0);
  if (n != static_cast<ssize_t>(rec.size()))
    return "cannot write " + p + ": " + (n < 0 ? std::strerror(errno) : "short write");
  next_ = 1 - k;
  return {};
}

std::string writeVehicleMemory(const std::string& path, const VehicleMemory& m) {
  VehicleMemoryWriter w(path);
  return w.write(m);
}

namespace {
std::optional<VehicleMemory> readSlot(const std::string& path, int id, std::string* error) {
  auto fail = [&](const std::string& e) -> std::optional<VehicleMemory> {
    *error = path + ": " + e;
    return std::nullopt;
  };
  std::ifstream f(path);
  if (!f) return fail("cannot open");
  std::stringstream ss;
  ss << f.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ss.str());
  } catch (const std::exception& e) {
    return fail(std::string("not JSON: ") + e.what());
  }
  VehicleMemory m;
  std::vector<double> times, coeffs;
  TrajectorySample& w = m.committed;
  double half_extent[3] = {0.0, 0.0, 0.0};
  try {
    if (j.at("schema").get<std::string>() != kSchema) return fail("not a vehicle memory");
    if (j.at("version").get<int>() != kVersion)
      return fail("version " + j.at("version").dump() + ", expected " + std::to_string(kVersion));
    w.id = j.at("id").get<int>();
    w.kind = TrajectoryKind::kAgent;
    w.committed = true;
    w.seq = j.at("seq").get<uint64_t>();
    w.stamp = j.at("stamp").get<double>();
    const auto h = j.at("half_extent").get<std::vector<double>>();
    if (h.size() != 3) return fail("half_extent must have 3 values");
    for (int k = 0; k < 3; ++k) half_extent[k] = h[k];
    times = j.at("times").get<std::vector<double>>();
    coeffs = j.at("coeffs").get<std::vector<double>>();
    m.last_seq = j.at("last_seq").get<uint64_t>();
  } catch (const std::exception& e) {
    return fail(std::string("malformed: ") + e.what());
  }
  if (w.id != id) return fail("it is agent " + std::to_string(w.id) + "'s, not " + std::to_string(id) + "'s");
  // The same checks as for a received trajectory.
  const Reject r = checkTrajectory(w.id, w.seq, w.stamp, half_extent, times.data(),
                                   static_cast<uint32_t>(times.size()), coeffs.data(),
                                   static_cast<uint32_t>(coeffs.size()));
  if (r != Reject::kNone) return fail(std::string("invalid trajectory: ") + toString(r));
  w.half_extent = Vec3(half_extent[0], half_extent[1], half_extent[2]);
  setFromFlat(times.data(), static_cast<uint32_t>(times.size()), coeffs.data(), &w.traj);
  if (m.last_seq < m.committed.seq) return fail("last_seq is below the committed trajectory's seq");
  return m;
}
}  // namespace

std::optional<VehicleMemory> readVehicleMemory(const std::string& path, int id, std::string* error) {
  std::string e[2];
  std::optional<VehicleMemory> best;
  for (int k = 0; k < 2; ++k) {
    std::optional<VehicleMemory> m = readSlot(slotPath(path, k), id, &e[k]);
    if (m && (!best || m->last_seq > best->last_seq)) best = std::move(m);
  }
  if (!best) *error = e[0] + "; " + e[1];
  return best;
}

}  // namespace mader::agent
