// The vehicle's memory: what is written is read back exactly, and a file that is missing,
// malformed, another agent's or carries an invalid trajectory is refused with a reason.
#include "mader_agent/vehicle_memory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "agent_test_util.hpp"
#include "mader_agent/outbox.hpp"

namespace mader::test {
namespace {

namespace fs = std::filesystem;

struct MemoryFixture : ::testing::Test {
  fs::path dir = fs::temp_directory_path() /
                 ("mader_vehicle_memory_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                  "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::string path = (dir / "vehicle3.json").string();
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  agent::VehicleMemory sample() const {
    agent::VehicleMemory m;
    PiecewisePolynomial p = lineTrajectory(Vec3(0.1, -2, 1), 1.25, Vec3(3, 0.7, 1.5), 2.5);
    const PiecewisePolynomial q = lineTrajectory(Vec3(3, 0.7, 1.5), 2.5, Vec3(3, 4, 1), 4.0);
    p.times.push_back(q.times[1]);
    p.coeffs.push_back(q.coeffs[0]);
    m.committed = agentMessage(3, 41, true, p, 0, 0.2).msg;
    m.last_seq = 42;
    return m;
  }
  void writeText(const std::string& text) {
    std::ofstream f(path, std::ios::trunc);
    f << text;
  }
  std::string refusal() {
    std::string e;
    EXPECT_FALSE(agent::readVehicleMemory(path, 3, &e).has_value());
    return e;
  }
};

TEST_F(MemoryFixture, WhatIsWrittenIsReadBackExactly) {
  const agent::VehicleMemory m = sample();
  ASSERT_EQ(agent::writeVehicleMemory(path, m), "");
  std::string e;
  const auto got = agent::readVehicleMemory(path, 3, &e);
  ASSERT_TRUE(got.has_value()) << e;
  EXPECT_EQ(got->last_seq, 42u);
  EXPECT_EQ(got->committed.seq, 41u);
  EXPECT_EQ(got->committed.id, 3);
  EXPECT_TRUE(got->committed.committed);
  EXPECT_EQ(got->committed.stamp, m.committed.stamp);
  EXPECT_EQ(got->committed.half_extent, m.committed.half_extent);
  ASSERT_EQ(got->committed.traj.times, m.committed.traj.times);
  for (double t = 1.0; t < 4.5; t += 0.01)
    EXPECT_EQ(got->committed.traj.position(t), m.committed.traj.position(t)) << t;
}

TEST_F(MemoryFixture, AShorterRecordReplacesALongerOneWholeInItsSlot) {
  agent::VehicleMemoryWriter w(path);
  agent::VehicleMemory m = sample();
  for (int i = 0; i < 20; ++i) {  // a long trajectory first
    m.committed.traj.times.push_back(m.committed.traj.times.back() + 0.5);
    m.committed.traj.coeffs.push_back(m.committed.traj.coeffs.back());
  }
  ASSERT_EQ(w.write(m), "");  // slot 0
  const auto long_size = fs::file_size(path);
  agent::VehicleMemory s = sample();
  s.last_seq = 43;
  ASSERT_EQ(w.write(s), "");  // slot 1
  s.last_seq = 44;
  ASSERT_EQ(w.write(s), "");  // slot 0 again: shorter, padded in place
  EXPECT_EQ(fs::file_size(path), long_size);
  std::string e;
  const auto got = agent::readVehicleMemory(path, 3, &e);
  ASSERT_TRUE(got.has_value()) << e;
  EXPECT_EQ(got->last_seq, 44u);
  EXPECT_EQ(got->committed.traj.times, s.committed.traj.times);
}

TEST_F(MemoryFixture, ASpoiledSlotLeavesTheRecordBeforeIt) {
  agent::VehicleMemoryWriter w(path);
  agent::VehicleMemory m = sample();
  m.last_seq = 50;
  ASSERT_EQ(w.write(m), "");  // slot 0
  m.committed.seq = 51;
  m.last_seq = 51;
  ASSERT_EQ(w.write(m), "");  // slot 1, then cut short as a killed write would leave it
  fs::resize_file(path + ".1", fs::file_size(path + ".1") / 2);
  std::string e;
  auto got = agent::readVehicleMemory(path, 3, &e);
  ASSERT_TRUE(got.has_value()) << e;
  EXPECT_EQ(got->last_seq, 50u);
  // Both spoiled: refused, with both reasons.
  fs::resize_file(path, 10);
  EXPECT_FALSE(agent::readVehicleMemory(path, 3, &e).has_value());
  EXPECT_NE(e.find(path + ": "), std::string::npos);
  EXPECT_NE(e.find(path + ".1: "), std::string::npos);
}

TEST_F(MemoryFixture, AFreshProcessDoesNotInheritAnEarlierRunsMemory) {
  {
    agent::VehicleMemoryWriter old(path);
    agent::VehicleMemory m = sample();
    m.last_seq = 900;
    ASSERT_EQ(old.write(m), "");
    ASSERT_EQ(old.write(m), "");
  }
  agent::VehicleMemoryWriter kept(path, /*fresh=*/false);  // a recovering process
  std::string e;
  EXPECT_EQ(agent::readVehicleMemory(path, 3, &e)->last_seq, 900u);
  agent::VehicleMemoryWriter fresh(path);  // a new run under the same name
  EXPECT_FALSE(agent::readVehicleMemory(path, 3, &e).has_value());
  agent::VehicleMemory m = sample();
  m.committed.seq = 1;
  m.last_seq = 1;
  ASSERT_EQ(fresh.write(m), "");
  EXPECT_EQ(agent::readVehicleMemory(path, 3, &e)->last_seq, 1u);
}

TEST_F(MemoryFixture, BadFilesAreRefusedWithAReason) {
  EXPECT_NE(refusal().find("cannot open"), std::string::npos);
  writeText("{\"schema\": \"mader-vehicle-memory\", \"vers");
  EXPECT_NE(refusal().find("not JSON"), std::string::npos);
  writeText("[1, 2, 3]");
  EXPECT_NE(refusal().find("malformed"), std::string::npos);
  writeText("{\"schema\": \"mader-plan-dump\", \"version\": 1}");
  EXPECT_NE(refusal().find("not a vehicle memory"), std::string::npos);
  // Another agent's memory.
  ASSERT_EQ(agent::writeVehicleMemory(path, sample()), "");
  std::string e;
  EXPECT_FALSE(agent::readVehicleMemory(path, 4, &e).has_value());
  EXPECT_NE(e.find("agent 3's, not 4's"), std::string::npos);
  // Invalid trajectories, as the wire would refuse them.
  agent::VehicleMemory m = sample();
  m.committed.traj.coeffs[1](0, 2) = std::numeric_limits<double>::quiet_NaN();
  ASSERT_EQ(agent::writeVehicleMemory(path, m), "");  // NaN is written as null
  EXPECT_FALSE(refusal().empty());
  m = sample();
  m.committed.traj.times[1] = m.committed.traj.times[0];
  ASSERT_EQ(agent::writeVehicleMemory(path, m), "");
  EXPECT_NE(refusal().find("bad_times"), std::string::npos);
  m = sample();
  m.last_seq = 7;
  ASSERT_EQ(agent::writeVehicleMemory(path, m), "");
  EXPECT_NE(refusal().find("last_seq"), std::string::npos);
}

TEST_F(MemoryFixture, AnUnwritableFolderIsAnError) {
  const std::string bad = (dir / "no" / "such" / "folder" / "v.json").string();
  EXPECT_NE(agent::writeVehicleMemory(bad, sample()), "");
}

TEST_F(MemoryFixture, TheOutboxKeepsTheLastCommitAndTheLastSeq) {
  FakeBus bus;
  agent::AgentConfig c = agentConfig(3, Vec3(0, 0, 1), Vec3(5, 0, 1), true);
  c.vehicle_file = path;
  agent::Outbox out(c, bus.join(3));
  const PiecewisePolynomial a = lineTrajectory(Vec3(0, 0, 1), 0.0, Vec3(1, 0, 1), 1.0);
  const PiecewisePolynomial b = lineTrajectory(Vec3(0, 0, 1), 0.5, Vec3(0, 1, 1), 1.5);
  out.publish(a, true, 0.0, 0.0);
  out.publish(b, false, 0.5, 0.5);  // a candidate: the vehicle still flies a
  std::string e;
  auto got = agent::readVehicleMemory(path, 3, &e);
  ASSERT_TRUE(got.has_value()) << e;
  EXPECT_EQ(got->committed.seq, 1u);
  EXPECT_EQ(got->last_seq, 2u);
  EXPECT_TRUE(got->committed.traj.position(0.9).isApprox(a.position(0.9)));
  out.publish(b, true, 0.6, 0.6);
  got = agent::readVehicleMemory(path, 3, &e);
  ASSERT_TRUE(got.has_value()) << e;
  EXPECT_EQ(got->committed.seq, 3u);
  EXPECT_EQ(got->last_seq, 3u);
  EXPECT_EQ(out.memoryErrors(), 0);
}

}  // namespace
}  // namespace mader::test
