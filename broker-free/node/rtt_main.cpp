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

namespace {
std::atomic<bool> g_running{true};
void onSignal(int) { g_running = false; }

double cpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

constexpr const char* kPingTopic = "mader/rtt_ping";
constexpr const char* kPongTopic = "mader/rtt_pong";
}  // namespace

int main(int argc, char** argv) {
  namespace dds = mader::dds;
  namespace sim = mader::sim;
  std::string role;
  uint32_t domain = 0;
  int count = 2000, segments = 10;
  double hz = 200.0, match_timeout = 20.0;
  dds::Security security;
  CLI::App app{"Round trip of a trajectory-sized message, plain or with DDS Security.",
               "mader-rtt"};
  app.add_option("--role", role, "ping or pong")->required();
  mader::cli::addInteger(app, "--domain", &domain, "DDS domain, in [0, 230]");
  mader::cli::addInteger(app, "--count", &count, "round trips, in [10, 1000000]");
  mader::cli::addInteger(app, "--segments", &segments, "segments of the trajectory, in [1, 2000]");
  mader::cli::addNumber(app, "--hz", &hz, "pings per second, in (0, 10000]");
  mader::cli::addNumber(app, "--match-timeout", &match_timeout,
                        "s the ping waits for a pong, in (0, 600]; exit 3 when none matched");
  app.add_option("--security", security.dir,
                 "DDS Security: folder of the credentials (launch-scripts/security.sh)")
      ->type_name("DIR");
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (role != "ping" && role != "pong")
    return mader::cli::usageError(app, "--role must be ping or pong");
  if (domain > 230) return mader::cli::usageError(app, "--domain must be in [0, 230]");
  if (count < 10 || count > 1000000)
    return mader::cli::usageError(app, "--count must be in [10, 1000000]");
  if (segments < 1 || segments > mader::kMaxSampleSegments)
    return mader::cli::usageError(app, "--segments must be in [1, 2000]");
  if (!(hz > 0 && hz <= 10000)) return mader::cli::usageError(app, "--hz must be in (0, 10000]");
  if (!(match_timeout > 0 && match_timeout <= 600))
    return mader::cli::usageError(app, "--match-timeout must be in (0, 600]");
  signal(SIGINT, onSignal);
  signal(SIGTERM, onSignal);
  const bool ping = role == "ping";
  if (security.enabled()) security.identity = dds::agentIdentity(ping ? 0 : 1);
  try {
    dds::Participant pp(domain, security);
    dds::Qos q;
    dds::setReliableQos(&q, 16);
    dds::Writer<mader_msgs_Trajectory> w(pp, &mader_msgs_Trajectory_desc,
                                         ping ? kPingTopic : kPongTopic, q);
    dds::Reader<mader_msgs_Trajectory> r(pp, &mader_msgs_Trajectory_desc,
                                         ping ? kPongTopic : kPingTopic, q);
    dds::WaitSet ws(pp);
    ws.attachReader(r.get());
    mader::TrajectorySample m;
    m.id = ping ? 0 : 1;
    for (int i = 0; i <= segments; ++i) m.traj.times.push_back(i * 0.1);
    m.traj.coeffs.assign(segments, mader::Mat34::Constant(0.5));
    dds::TrajectoryEncoder enc;
    if (!ping) {
      bool done = false;
      while (g_running && !done) {
        ws.wait(0.1);
        r.take([&](const mader_msgs_Trajectory& in, const dds_sample_info_t& info) {
          if (!info.valid_data) return;
          if (in.seq == 0) done = true;
          m.seq = in.seq;
          w.write(enc.encode(m));
        });
      }
      return 0;
    }
    // Wait for the pong to match both ways.
    const double give_up = sim::SimClock::realtimeNow() + match_timeout;
    for (;;) {
      dds_publication_matched_status_t pm{};
      dds_subscription_matched_status_t sm{};
      dds_get_publication_matched_status(w.get(), &pm);
      dds_get_subscription_matched_status(r.get(), &sm);
      if (pm.current_count > 0 && sm.current_count > 0) break;
      if (!g_running) return 1;
      if (sim::SimClock::realtimeNow() > give_up) {
        std::cerr << "mader-rtt ping: no pong matched within " << match_timeout << " s\n";
        return 3;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the crypto tokens settle
    std::vector<double> rtt_us;
    const double period = 1.0 / hz;
    const double cpu0 = cpuSeconds();
    for (int i = 1; g_running && i <= count; ++i) {
      const double t0 = sim::SimClock::realtimeNow();
      m.seq = static_cast<uint64_t>(i);
      w.write(enc.encode(m));
      bool back = false;
      while (g_running && !back && sim::SimClock::realtimeNow() - t0 < 1.0) {
        ws.wait(0.05);
        r.take([&](const mader_msgs_Trajectory& in, const dds_sample_info_t& info) {
          if (info.valid_data && in.seq == m.seq) back = true;
        });
      }
      const double t1 = sim::SimClock::realtimeNow();
      if (back) rtt_us.push_back(1e6 * (t1 - t0));
      const double rest = period - (t1 - t0);
      if (rest > 0) std::this_thread::sleep_for(std::chrono::duration<double>(rest));
    }
    const double cpu = cpuSeconds() - cpu0;
    m.seq = 0;
    w.write(enc.encode(m));  // the pong stops
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (rtt_us.empty()) throw std::runtime_error("no round trip completed");
    std::sort(rtt_us.begin(), rtt_us.end());
    auto at = [&](double f) {
      return rtt_us[std::min(rtt_us.size() - 1, static_cast<size_t>(f * rtt_us.size()))];
    };
    std::cout << nlohmann::json{{"secure", security.enabled()},
                                {"segments", segments},
                                {"bytes", 8 * (segments + 1) + 96 * segments},
                                {"round_trips", rtt_us.size()},
                                {"lost", count - static_cast<int>(rtt_us.size())},
                                {"rtt_median_us", at(0.5)},
                                {"rtt_p95_us", at(0.95)},
                                {"rtt_max_us", rtt_us.back()},
                                {"ping_cpu_us_per_round_trip",
                                 1e6 * cpu / static_cast<double>(count)}}
                     .dump()
              << "\n";
  } catch (const std::exception& e) {
    std::cerr << "mader-rtt " << role << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}
