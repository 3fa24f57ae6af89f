// mader-hostile: publishes malformed and hostile trajectory messages while a swap runs, to show
// that receivers reject and count them and that the run stays safe (docs/faults.md).
//   mader-hostile --domain D --epoch E [--rate R] [--kinds all|K1,K2,...] [--seed S]
//                 [--period S] [--flood-hz F] [--forge-ids 0,1] [--duration S]
//                 [--security DIR [--identity NAME]]
// Against a secure swarm (docs/security.md) it runs either without credentials (a plain
// participant: nobody authenticates it, nothing it writes arrives) or, with --security, as an
// authenticated identity of its own (default "hostile", which may publish in partition "hostile"
// only): what it writes arrives, and every sample claiming an agent's id is refused as forged.
// Kinds (each sent once per period of simulation time):
//   nan      a coefficient NaN            inf       the stamp +inf
//   times    non-increasing breakpoints   sizes     coefficients not 12 per segment
//   huge     more segments than allowed   kind      an unknown kind byte
//   id       a negative id                extent    a negative half-extent
//   future   a stamp far in the future    skew      a trajectory starting far from its stamp
//   past     a valid trajectory far in the past, under an unused id
//   flood    valid trajectories under ids 5000.. at --flood-hz, parked far away
//   forged   a valid trajectory claiming a real agent's id (--forge-ids) with a huge seq
//   ack      acknowledgements (robust mode's commit) claiming to come from the --forge-ids, of
//            sequence numbers nobody has published, to agents 0..31; and malformed ones
// Raw wire structs are written directly (no encoder, no validation), as an attacker would.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "mader_cli/cli.hpp"
#include "mader_sim/clock.hpp"
#include "mader_dds/dds.hpp"
#include "mader_dds/wire.hpp"

namespace {

std::atomic<bool> g_running{true};
void onSignal(int) { g_running = false; }

const std::vector<std::string> kAllKinds = {"nan",    "inf",  "times", "sizes",  "huge",  "kind", "id",
                                            "extent", "future", "skew", "past", "flood", "forged", "ack"};

// A raw trajectory message: a hold at p over [t0, t0 + segs * 0.5].
struct Raw {
  mader_msgs_Trajectory w{};
  std::vector<double> times, coeffs;
  Raw(int id, uint8_t kind, uint64_t seq, double stamp, double t0, int segs, double x, double y,
      double z) {
    for (int i = 0; i <= segs; ++i) times.push_back(t0 + 0.5 * i);
    for (int i = 0; i < segs; ++i) {
      for (double p : {x, y, z}) {
        coeffs.insert(coeffs.end(), {0.0, 0.0, 0.0, p});
      }
    }
    w.id = id;
    w.kind = kind;
    w.committed = true;
    w.seq = seq;
    w.stamp = stamp;
    for (double& h : w.half_extent) h = 0.15;
  }
  const mader_msgs_Trajectory& wire() {
    w.times._buffer = times.data();
    w.times._length = w.times._maximum = static_cast<uint32_t>(times.size());
    w.times._release = false;
    w.coeffs._buffer = coeffs.data();
    w.coeffs._length = w.coeffs._maximum = static_cast<uint32_t>(coeffs.size());
    w.coeffs._release = false;
    return w;
  }
};

}  // namespace

int main(int argc, char** argv) {
  uint32_t domain = 0;
  double epoch = 0.0, rate = 1.0, period = 0.1, flood_hz = 200.0, duration = -1.0;
  uint64_t seed = 1;
  std::set<std::string> kinds(kAllKinds.begin(), kAllKinds.end());
  std::vector<int> forge_ids = {0};
  CLI::App app{
      "Publishes malformed and hostile trajectory messages while a swap runs.\n"
      "kinds: nan inf times sizes huge kind id extent future skew past flood forged ack",
      "mader-hostile"};
  mader::cli::addInteger(app, "--domain", &domain, "DDS domain, in [0, 230]");
  mader::cli::addNumber(app, "--epoch", &epoch, "simulation time 0 (unix s; 0: now)");
  mader::cli::addNumber(app, "--rate", &rate, "simulation seconds per second");
  mader::cli::addInteger(app, "--seed", &seed, "random seed");
  mader::cli::addNumber(app, "--period", &period,
                        "s of simulation time between rounds, in [0.001, 60]");
  mader::cli::addNumber(app, "--flood-hz", &flood_hz,
                        "messages per second of the flood kind, in (0, 5000]");
  mader::cli::addNumber(app, "--duration", &duration,
                        "s of simulation time to run (< 0: until stopped)");
  mader::cli::addNameList(
      app, "--kinds",
      [&](const std::vector<std::string>& items) -> std::string {
        kinds.clear();
        for (const std::string& k : items) {
          if (k == "all") {
            kinds.insert(kAllKinds.begin(), kAllKinds.end());
          } else if (std::find(kAllKinds.begin(), kAllKinds.end(), k) != kAllKinds.end()) {
            kinds.insert(k);
          } else {
            return "unknown kind '" + k + "'";
          }
        }
        return {};
      },
      "all", "the kinds to send: all, or a list of them");
  mader::cli::addIdList(app, "--forge-ids", &forge_ids, "the agent ids the forged kinds claim");
  mader::dds::Security security;
  security.identity = mader::dds::kHostileIdentity;
  app.add_option("--security", security.dir,
                 "DDS Security: folder of credentials (launch-scripts/security.sh) to authenticate with")
      ->type_name("DIR");
  app.add_option("--identity", security.identity, "with --security: the identity to use")
      ->type_name("NAME")
      ->capture_default_str();
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (domain > 230) return mader::cli::usageError(app, "--domain must be in [0, 230]");
  if (!(period >= 0.001 && period <= 60)) {
    return mader::cli::usageError(app, "--period must be in [0.001, 60] s");
  }
  if (!(flood_hz > 0 && flood_hz <= 5000)) {
    return mader::cli::usageError(app, "--flood-hz must be in (0, 5000]");
  }
  if (kinds.empty()) return mader::cli::usageError(app, "--kinds: none given");
  if (const std::string e = mader::sim::resolveClock(&epoch, rate); !e.empty()) {
    return mader::cli::usageError(app, e);
  }
  signal(SIGINT, onSignal);
  signal(SIGTERM, onSignal);
  std::map<std::string, long> sent;
  try {
    namespace dds = mader::dds;
    namespace sim = mader::sim;
    const sim::SimClock clock(epoch, rate);
    dds::Participant pp(domain, security);
    dds::Qos durable;
    dds::setDurableQos(&durable);
    dds::Writer<mader_msgs_Trajectory> w(pp, &mader_msgs_Trajectory_desc, dds::kTrajectoryTopic, durable);
    dds::Qos ack_q;
    dds::setReliableQos(&ack_q, 1);
    dds::Writer<mader_msgs_Ack> ack_w(pp, &mader_msgs_Ack_desc, dds::kAckTopic, ack_q);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> far(200.0, 400.0);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    while (g_running && clock.now() < 0.0) clock.sleepFor(std::min(0.05, -clock.now()));
    double next_round = clock.now(), next_flood = clock.now();
    uint64_t seq = 1;
    int flood_id = 0;
    auto send = [&](const std::string& kind, Raw& r) {
      if (w.write(r.wire())) ++sent[kind];
    };
    while (g_running && (duration < 0 || clock.now() < duration)) {
      const double now = clock.now();
      if (now >= next_round) {
        next_round += period;
        ++seq;
        const int junk_id = 900;
        if (kinds.count("nan")) {
          Raw r(junk_id, 0, seq, now, now, 4, 0, 0, 1);
          r.coeffs[5] = nan;
          send("nan", r);
        }
        if (kinds.count("inf")) {
          Raw r(junk_id + 1, 0, seq, inf, now, 4, 0, 0, 1);
          send("inf", r);
        }
        if (kinds.count("times")) {
          Raw r(junk_id + 2, 0, seq, now, now, 4, 0, 0, 1);
          r.times[2] = r.times[1];
          send("times", r);
        }
        if (kinds.count("sizes")) {
          Raw r(junk_id + 3, 0, seq, now, now, 4, 0, 0, 1);
          r.coeffs.pop_back();
          send("sizes", r);
        }
        if (kinds.count("huge")) {
          Raw r(junk_id + 4, 0, seq, now, now, 5000, 0, 0, 1);
          send("huge", r);
        }
        if (kinds.count("kind")) {
          Raw r(junk_id + 5, 7, seq, now, now, 4, 0, 0, 1);
          send("kind", r);
        }
        if (kinds.count("id")) {
          Raw r(-3, 0, seq, now, now, 4, 0, 0, 1);
          send("id", r);
        }
        if (kinds.count("extent")) {
          Raw r(junk_id + 6, 0, seq, now, now, 4, 0, 0, 1);
          r.w.half_extent[1] = -1.0;
          send("extent", r);
        }
        if (kinds.count("future")) {
          Raw r(junk_id + 7, 0, seq, now + 1e5, now + 1e5, 4, 0, 0, 1);
          send("future", r);
        }
        if (kinds.count("skew")) {
          Raw r(junk_id + 8, 0, seq, now, now + 500, 4, 0, 0, 1);
          send("skew", r);
        }
        if (kinds.count("past")) {
          Raw r(junk_id + 9, 0, seq, now - 1e6, now - 1e6, 4, far(rng), far(rng), 1);
          send("past", r);
        }
        if (kinds.count("forged")) {
          for (int id : forge_ids) {
            // Parked far away with a sequence number no real sender reaches: if accepted, the
            // others would plan as if agent `id` were elsewhere and ignore its real messages.
            Raw r(id, 0, (uint64_t{1} << 62) + seq, now, now, 4, far(rng), far(rng), 30);
            send("forged", r);
          }
        }
        if (kinds.count("ack")) {
          auto sendAck = [&](int from, int to, uint64_t s) {
            mader_msgs_Ack a{};
            a.from = from;
            a.to = to;
            a.seq = s;
            if (ack_w.write(a)) ++sent["ack"];
          };
          // If accepted, `to` would commit without `from` having its candidate.
          for (int id : forge_ids)
            for (int to = 0; to < 32; ++to)
              if (to != id) sendAck(id, to, (uint64_t{1} << 62) + seq);
          sendAck(-1, 0, seq);  // bad id
          sendAck(2, 2, seq);   // an acknowledgement of oneself
          sendAck(1, 0, 0);     // of a seq never published
        }
      }
      if (kinds.count("flood")) {
        while (next_flood <= now) {
          next_flood += 1.0 / flood_hz;
          ++flood_id;
          Raw r(5000 + flood_id % 100, 0, seq * 1000 + flood_id, now, now, 4, far(rng), far(rng), 1);
          send("flood", r);
        }
      }
      const double until = kinds.count("flood") ? std::min(next_round, next_flood) : next_round;
      clock.sleepUntil(std::max(until, clock.now() + 1e-4));
    }
  } catch (const std::exception& ex) {
    std::cerr << "mader-hostile: " << ex.what() << "\n";
    return 1;
  }
  std::cout << nlohmann::json{{"sent", sent}}.dump() << "\n";
  return 0;
}
