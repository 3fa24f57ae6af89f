// mader-rtt: the round trip of a trajectory-sized message between two processes, plain or with
// DDS Security (docs/security.md, "Cost"). The ping (identity agent0) writes a trajectory of
// --segments segments on its own topic, the pong (agent1) writes it back, the ping measures.
//   mader-rtt --role pong --domain D [--security DIR]
//   mader-rtt --role ping --domain D [--security DIR] [--count N] [--segments S] [--hz F]
//             [--match-timeout S]
// The ping prints one JSON line: the round trip's median, p95 and max (µs), the count, and the
// CPU time (user + system) each process spent per round trip (µs); the pong exits when the ping
// tells it to (a message with seq 0). A ping that does not match a pong within --match-timeout
// seconds exits 3 (the test of authentication uses it: differently credentialled processes
// never match).
#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "mader_cli/cli.hpp"
#include "mader_sim/clock.hpp"
#include "mader_dds/dds.hpp"
#include "mader_dds/wire.hpp"
#include "mader_cli/stop.hpp"

namespace {
namespace sim = mader::sim;
std::atomic<bool>& g_running = mader::cli::stopFlag();

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

constexpr const char* kPingTopic = "mader/rtt_ping";
constexpr const char* kPongTopic = "mader/rtt_pong";

namespace dds = mader::dds;

struct Options {
  std::string role;
  uint32_t domain = 0;
  int count = 2000, segments = 10;
  double hz = 200.0, match_timeout = 20.0;
  dds::Security security;
};

// -1 when the program goes on, else its exit status (0 after --help, 2 after a bad command line).
int parseOptions(int argc, char** argv, Options* o) {
  CLI::App app{"Round trip of a trajectory-sized message, plain or with DDS Security.",
               "mader-rtt"};
  app.add_option("--role", o->role, "ping or pong")->required();
  mader::cli::addInteger(app, "--domain", &o->domain, "DDS domain, in [0, 230]");
  mader::cli::addInteger(app, "--count", &o->count, "round trips, in [10, 1000000]");
  mader::cli::addInteger(app, "--segments", &o->segments, "segments of the trajectory, in [1, 2000]");
  mader::cli::addNumber(app, "--hz", &o->hz, "pings per second, in (0, 10000]");
  mader::cli::addNumber(app, "--match-timeout", &o->match_timeout,
                        "s the ping waits for a pong, in (0, 600]; exit 3 when none matched");
  app.add_option("--security", o->security.dir,
                 "DDS Security: folder of the credentials (launcher/mader credentials)")
      ->type_name("DIR");
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (o->role != "ping" && o->role != "pong")
    return mader::cli::usageError(app, "--role must be ping or pong");
  if (o->domain > 230) return mader::cli::usageError(app, "--domain must be in [0, 230]");
  if (o->count < 10 || o->count > 1000000)
    return mader::cli::usageError(app, "--count must be in [10, 1000000]");
  if (o->segments < 1 || o->segments > mader::kMaxSampleSegments)
    return mader::cli::usageError(app, "--segments must be in [1, 2000]");
  if (!(o->hz > 0 && o->hz <= 10000)) return mader::cli::usageError(app, "--hz must be in (0, 10000]");
  if (!(o->match_timeout > 0 && o->match_timeout <= 600))
    return mader::cli::usageError(app, "--match-timeout must be in (0, 600]");
  return -1;
}

// One side's endpoints: its writer on its own topic, its reader on the other's, and the
// message it sends.
struct Endpoints {
  Endpoints(const Options& o, bool ping)
      : pp(o.domain, o.security),
        w(pp, &mader_msgs_Trajectory_desc, ping ? kPingTopic : kPongTopic, reliable(&q)),
        r(pp, &mader_msgs_Trajectory_desc, ping ? kPongTopic : kPingTopic, q),
        ws(pp) {
    ws.attachReader(r.get());
    m.id = ping ? 0 : 1;
    for (int i = 0; i <= o.segments; ++i) m.traj.times.push_back(i * 0.1);
    m.traj.coeffs.assign(o.segments, mader::Mat34::Constant(0.5));
  }
  static const dds::Qos& reliable(dds::Qos* q) {
    dds::setReliableQos(q, 16);
    return *q;
  }
  void send() { w.write(enc.encode(m)); }

  dds::Participant pp;
  dds::Qos q;
  dds::Writer<mader_msgs_Trajectory> w;
  dds::Reader<mader_msgs_Trajectory> r;
  dds::WaitSet ws;
  mader::TrajectorySample m;
  dds::TrajectoryEncoder enc;
};

// The pong: every message back, until the one with seq 0.
int pong(Endpoints& e) {
  bool done = false;
  while (g_running && !done) {
    e.ws.wait(0.1);
    e.r.take([&](const mader_msgs_Trajectory& in, const dds_sample_info_t& info) {
      if (!info.valid_data) return;
      if (in.seq == 0) done = true;
      e.m.seq = in.seq;
      e.send();
    });
  }
  return 0;
}

// Waits for the pong to match both ways: -1 once it did, else the exit status (1 when
// stopped, 3 after the timeout).
int awaitPong(Endpoints& e, double match_timeout) {
  const double give_up = sim::SimClock::realtimeNow() + match_timeout;
  for (;;) {
    dds_publication_matched_status_t pm{};
    dds_subscription_matched_status_t sm{};
    dds_get_publication_matched_status(e.w.get(), &pm);
    dds_get_subscription_matched_status(e.r.get(), &sm);
    if (pm.current_count > 0 && sm.current_count > 0) return -1;
    if (!g_running) return 1;
    if (sim::SimClock::realtimeNow() > give_up) {
      std::cerr << "mader-rtt ping: no pong matched within " << match_timeout << " s\n";
      return 3;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

// The round trips (µs) of o.count pings at o.hz; *cpu: the CPU seconds they took.
std::vector<double> roundTrips(Endpoints& e, const Options& o, double* cpu) {
  std::vector<double> rtt_us;
  const double period = 1.0 / o.hz;
  const double cpu0 = cpuSeconds();
  for (int i = 1; g_running && i <= o.count; ++i) {
    const double t0 = sim::SimClock::realtimeNow();
    e.m.seq = static_cast<uint64_t>(i);
    e.send();
    bool back = false;
    while (g_running && !back && sim::SimClock::realtimeNow() - t0 < 1.0) {
      e.ws.wait(0.05);
      e.r.take([&](const mader_msgs_Trajectory& in, const dds_sample_info_t& info) {
        if (info.valid_data && in.seq == e.m.seq) back = true;
      });
    }
    const double t1 = sim::SimClock::realtimeNow();
    if (back) rtt_us.push_back(1e6 * (t1 - t0));
    const double rest = period - (t1 - t0);
    if (rest > 0) std::this_thread::sleep_for(std::chrono::duration<double>(rest));
  }
  *cpu = cpuSeconds() - cpu0;
  return rtt_us;
}

// The ping: matched, the round trips, the pong stopped, the JSON line printed.
int ping(Endpoints& e, const Options& o) {
  if (const int rc = awaitPong(e, o.match_timeout); rc >= 0) return rc;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the crypto tokens settle
  double cpu = 0.0;
  std::vector<double> rtt_us = roundTrips(e, o, &cpu);
  e.m.seq = 0;
  e.send();  // the pong stops
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  if (rtt_us.empty()) throw std::runtime_error("no round trip completed");
  std::sort(rtt_us.begin(), rtt_us.end());
  auto at = [&](double f) {
    return rtt_us[std::min(rtt_us.size() - 1, static_cast<size_t>(f * rtt_us.size()))];
  };
  std::cout << nlohmann::json{{"secure", o.security.enabled()},
                              {"segments", o.segments},
                              {"bytes", 8 * (o.segments + 1) + 96 * o.segments},
                              {"round_trips", rtt_us.size()},
                              {"lost", o.count - static_cast<int>(rtt_us.size())},
                              {"rtt_median_us", at(0.5)},
                              {"rtt_p95_us", at(0.95)},
                              {"rtt_max_us", rtt_us.back()},
                              {"ping_cpu_us_per_round_trip",
                               1e6 * cpu / static_cast<double>(o.count)}}
                   .dump()
            << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parseOptions(argc, argv, &o); rc >= 0) return rc;
  mader::cli::stopOnSignals();
  const bool is_ping = o.role == "ping";
  if (o.security.enabled()) o.security.identity = dds::agentIdentity(is_ping ? 0 : 1);
  try {
    Endpoints e(o, is_ping);
    return is_ping ? ping(e, o) : pong(e);
  } catch (const std::exception& e) {
    std::cerr << "mader-rtt " << o.role << ": " << e.what() << "\n";
    return 1;
  }
}
