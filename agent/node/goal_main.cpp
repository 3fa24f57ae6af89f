// mader-goal: sends a running agent a new terminal goal.
//   mader-goal --id K --goal x,y,z [--domain D]
#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>

#include "mader_dds/dds.hpp"
#include "mader_dds/wire.hpp"

int main(int argc, char** argv) {
  int id = -1;
  uint32_t domain = 0;
  mader::Vec3 goal = mader::Vec3::Zero();
  bool has_goal = false;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string k = argv[i];
      if (i + 1 >= argc) throw std::runtime_error("missing value after " + k);
      const std::string v = argv[++i];
      if (k == "--id") id = std::stoi(v);
      else if (k == "--domain") domain = static_cast<uint32_t>(std::stoul(v));
      else if (k == "--goal") {
        std::istringstream in(v);
        char c1 = 0, c2 = 0;
        double x, y, z;
        if (!(in >> x >> c1 >> y >> c2 >> z) || c1 != ',' || c2 != ',') throw std::runtime_error("--goal: expected x,y,z");
        goal = mader::Vec3(x, y, z);
        has_goal = goal.allFinite();
      } else throw std::runtime_error("unknown argument " + k);
    }
    if (id < 0 || id >= mader::dds::kMaxId || !has_goal || domain > 230) {
      throw std::runtime_error("need --id in [0, 1e6), a finite --goal x,y,z, --domain <= 230");
    }
  } catch (const std::exception& e) {
    std::cerr << "mader-goal: " << e.what() << "\nusage: mader-goal --id K --goal x,y,z [--domain D]\n";
    return 2;
  }
  try {
    mader::dds::Participant pp(domain);
    mader::dds::Qos q;
    mader::dds::setReliableQos(&q, 16);
    mader::dds::Writer<mader_msgs_Goal> w(pp, &mader_msgs_Goal_desc, mader::dds::kGoalTopic, q);
    // Give discovery a moment, then publish a few times (the agent keeps the newest).
    mader::dds::GoalMsg g;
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
