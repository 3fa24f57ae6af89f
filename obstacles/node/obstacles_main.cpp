// mader-obstacles: publishes every dynamic obstacle's predicted trajectory over a horizon,
// refreshed periodically (exact piecewise cubics, fit error folded into the half-extents),
// and the static map once (OctoMap binary, transient-local).
#include <octomap/OcTree.h>
#include <signal.h>

#include <atomic>
#include <cmath>
#include <iostream>
#include <sstream>
#include <string>

#include "mader_cli/cli.hpp"
#include "mader_scenario/static_map.hpp"
#include "mader_sim/clock.hpp"
#include "mader_dds/dds.hpp"
#include "mader_dds/wire.hpp"
#include "mader_obstacles/fit.hpp"
#include "mader_scenario/scenario.hpp"
#include "mader_cli/stop.hpp"

using namespace mader;

namespace {
namespace sim = mader::sim;
std::atomic<bool>& g_running = mader::cli::stopFlag();

struct Options {
  std::string path;
  uint32_t domain = 0;
  double epoch = 0.0, rate = 1.0, horizon = 6.0, refresh = 0.5;
  dds::Security security;
  scenario::Scenario sc;
};

// -1 when the program goes on, else its exit status (0 after --help, 2 after a bad command line
// or scenario).
int parseOptions(int argc, char** argv, Options* o) {
  CLI::App app{
      "Publishes every dynamic obstacle's predicted trajectory, refreshed periodically, and\n"
      "the static map once.",
      "mader-obstacles"};
  app.add_option("--scenario", o->path, "the scenario file (docs/scenarios.md)")
      ->type_name("S.yaml")
      ->required();
  mader::cli::addInteger(app, "--domain", &o->domain, "DDS domain, in [0, 230]");
  app.add_option("--security", o->security.dir,
                 "DDS Security: folder of the credentials (launcher/mader credentials); this "
                 "process is identity 'obstacles'")
      ->type_name("DIR");
  mader::cli::addNumber(app, "--epoch", &o->epoch, "simulation time 0 (unix s; 0: now)");
  mader::cli::addNumber(app, "--rate", &o->rate, "simulation seconds per second");
  mader::cli::addNumber(app, "--horizon", &o->horizon, "s of prediction published, in (0.5, 600]");
  mader::cli::addNumber(app, "--refresh", &o->refresh, "s between publications, in (0, horizon / 2)");
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (!(o->horizon > 0.5) || !(o->refresh > 0.0) || !(o->refresh < o->horizon / 2) ||
      o->horizon > 600) {
    return mader::cli::usageError(app, "need 0.5 < horizon <= 600 and 0 < refresh < horizon / 2");
  }
  if (o->domain > 230) return mader::cli::usageError(app, "--domain must be in [0, 230]");
  if (const std::string e = scenario::loadScenario(o->path, &o->sc); !e.empty()) {
    std::cerr << "mader-obstacles: " << o->path << ": " << e << "\n";
    return 2;
  }
  if (const std::string e = sim::resolveClock(&o->epoch, o->rate); !e.empty()) {
    return mader::cli::usageError(app, e);
  }
  return -1;
}

// The static map: the scenario's boxes (and its .bt file, if any), written once when not empty.
void publishMap(const scenario::Scenario& sc, dds::Writer<mader_msgs_StaticMap>& map_w) {
  std::string map_error;
  std::unique_ptr<octomap::OcTree> map = scenario::buildStaticMap(sc, &map_error);
  if (!map) throw std::runtime_error(map_error);
  octomap::OcTree& tree = *map;
  if (tree.size() == 0) return;
  std::ostringstream os;
  tree.writeBinary(os);
  const std::string bytes = os.str();
  std::vector<uint8_t> buf(bytes.begin(), bytes.end());
  mader_msgs_StaticMap m{};
  m.id = 0;
  m.seq = 1;
  m.resolution = tree.getResolution();
  m.data._buffer = buf.data();
  m.data._length = m.data._maximum = static_cast<uint32_t>(buf.size());
  m.data._release = false;
  map_w.write(m);
}

// Every dynamic obstacle's prediction from now, numbered seq.
void publishPredictions(const Options& o, double now, uint64_t seq, int segments,
                        dds::TrajectoryEncoder* enc, dds::Writer<mader_msgs_Trajectory>& traj_w) {
  for (const scenario::ObstacleSpec& ob : o.sc.dynamic_obstacles) {
    const obstacles::FitResult fit = obstacles::fitPrediction(ob.model, now, o.horizon, segments);
    if (!fit.ok()) {
      std::cerr << "mader-obstacles: obstacle " << ob.id << ": " << fit.error << "\n";
      continue;
    }
    mader::TrajectorySample m;
    m.id = ob.id;
    m.kind = mader::TrajectoryKind::kDynamicObstacle;
    m.committed = true;
    m.seq = seq;
    m.stamp = now;
    m.half_extent = fit.inflated_half_extent;
    m.traj = fit.trajectory;
    traj_w.write(enc->encode(m));
  }
}

void run(Options& o) {
  const sim::SimClock clock(o.epoch, o.rate);
  if (o.security.enabled()) o.security.identity = dds::kObstaclesIdentity;
  dds::Participant pp(o.domain, o.security);
  dds::Qos durable;
  dds::setDurableQos(&durable);
  dds::Writer<mader_msgs_Trajectory> traj_w(pp, &mader_msgs_Trajectory_desc, dds::kTrajectoryTopic, durable);
  dds::Writer<mader_msgs_StaticMap> map_w(pp, &mader_msgs_StaticMap_desc, dds::kMapTopic, durable);
  publishMap(o.sc, map_w);
  const int segments = std::max(1, static_cast<int>(std::ceil(o.horizon / 0.1)));
  dds::TrajectoryEncoder enc;
  uint64_t seq = 0;
  while (g_running) {
    const double now = clock.now();
    ++seq;
    publishPredictions(o, now, seq, segments, &enc, traj_w);
    clock.sleepUntil(now + o.refresh);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parseOptions(argc, argv, &o); rc >= 0) return rc;
  mader::cli::stopOnSignals();
  try {
    run(o);
  } catch (const std::exception& ex) {
    std::cerr << "mader-obstacles: " << ex.what() << "\n";
    return 1;
  }
  return 0;
}
