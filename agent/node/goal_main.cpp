// mader-goal: sends a running agent a new terminal goal.
//   mader-goal --id K --goal x,y,z [--domain D] [--security DIR]
#include <chrono>
#include <cmath>
#include <iostream>
#include <string>
#include <thread>

#include "mader_cli/cli.hpp"
#include "mader_dds/dds.hpp"
#include "mader_dds/wire.hpp"

int main(int argc, char** argv) {
  int id = -1;
  uint32_t domain = 0;
  mader::Vec3 goal = mader::Vec3::Zero();
  CLI::App app{"Sends a running agent a new terminal goal.", "mader-goal"};
  mader::cli::addInteger(app, "--id", &id, "the agent's id, in [0, 1e6)")
      ->required()
      ->default_str("");
  mader::cli::addVec3(app, "--goal", &goal, "the new goal x,y,z (m)")->required();
  mader::cli::addInteger(app, "--domain", &domain, "DDS domain, in [0, 230]");
  mader::dds::Security security;
  app.add_option("--security", security.dir,
                 "DDS Security: folder of the credentials (launcher/mader credentials); the tool "
                 "is identity 'goal'")
      ->type_name("DIR");
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (id < 0 || id >= mader::kMaxId)
    return mader::cli::usageError(app, "--id must be in [0, 1e6)");
  if (domain > 230) return mader::cli::usageError(app, "--domain must be in [0, 230]");
  try {
    if (security.enabled()) security.identity = mader::dds::kGoalIdentity;
    mader::dds::Participant pp(domain, security);
    mader::dds::Qos q;
    mader::dds::setReliableQos(&q, 16);
    mader::dds::Writer<mader_msgs_Goal> w(pp, &mader_msgs_Goal_desc, mader::dds::kGoalTopic, q);
    // A secure participant authenticates first: wait (up to 5 s) for the agents to match.
    for (int k = 0; security.enabled() && k < 100; ++k) {
      dds_publication_matched_status_t st{};
      if (dds_get_publication_matched_status(w.get(), &st) >= 0 && st.current_count > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    // Give discovery a moment, then publish a few times (the agent keeps the newest).
    mader::GoalSample g;
    g.id = id;
    g.goal = goal;
    for (int k = 0; k < 5; ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      g.seq = static_cast<uint64_t>(k + 1);
      w.write(mader::dds::encode(g));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  } catch (const std::exception& e) {
    std::cerr << "mader-goal: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
