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
#include "mader_cli/stop.hpp"

namespace {
namespace sim = mader::sim;

std::atomic<bool>& g_running = mader::cli::stopFlag();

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

// The command line.
struct Options {
  uint32_t domain = 0;
  double epoch = 0.0, rate = 1.0, period = 0.1, flood_hz = 200.0, duration = -1.0;
  uint64_t seed = 1;
  std::set<std::string> kinds{kAllKinds.begin(), kAllKinds.end()};
  std::vector<int> forge_ids = {0};
  mader::dds::Security security;
};

void addOptions(CLI::App& app, Options* o) {
  mader::cli::addInteger(app, "--domain", &o->domain, "DDS domain, in [0, 230]");
  mader::cli::addNumber(app, "--epoch", &o->epoch, "simulation time 0 (unix s; 0: now)");
  mader::cli::addNumber(app, "--rate", &o->rate, "simulation seconds per second");
  mader::cli::addInteger(app, "--seed", &o->seed, "random seed");
  mader::cli::addNumber(app, "--period", &o->period,
                        "s of simulation time between rounds, in [0.001, 60]");
  mader::cli::addNumber(app, "--flood-hz", &o->flood_hz,
                        "messages per second of the flood kind, in (0, 5000]");
  mader::cli::addNumber(app, "--duration", &o->duration,
                        "s of simulation time to run (< 0: until stopped)");
  mader::cli::addNameList(
      app, "--kinds",
      [o](const std::vector<std::string>& items) -> std::string {
        o->kinds.clear();
        for (const std::string& k : items) {
          if (k == "all") {
            o->kinds.insert(kAllKinds.begin(), kAllKinds.end());
          } else if (std::find(kAllKinds.begin(), kAllKinds.end(), k) != kAllKinds.end()) {
            o->kinds.insert(k);
          } else {
            return "unknown kind '" + k + "'";
          }
        }
        return {};
      },
      "all", "the kinds to send: all, or a list of them");
  mader::cli::addIdList(app, "--forge-ids", &o->forge_ids, "the agent ids the forged kinds claim");
  o->security.identity = mader::dds::kHostileIdentity;
  app.add_option(
         "--security", o->security.dir,
         "DDS Security: folder of credentials (launcher/mader credentials) to authenticate with")
      ->type_name("DIR");
  app.add_option("--identity", o->security.identity, "with --security: the identity to use")
      ->type_name("NAME")
      ->capture_default_str();
}

// -1 when the program goes on, else its exit status (0 after --help, 2 after a bad command line).
int parseOptions(int argc, char** argv, Options* o) {
  CLI::App app{
      "Publishes malformed and hostile trajectory messages while a swap runs.\n"
      "kinds: nan inf times sizes huge kind id extent future skew past flood forged ack",
      "mader-hostile"};
  addOptions(app, o);
  if (const int rc = mader::cli::parse(app, argc, argv); rc >= 0) return rc;
  if (o->domain > 230) return mader::cli::usageError(app, "--domain must be in [0, 230]");
  if (!(o->period >= 0.001 && o->period <= 60)) {
    return mader::cli::usageError(app, "--period must be in [0.001, 60] s");
  }
  if (!(o->flood_hz > 0 && o->flood_hz <= 5000)) {
    return mader::cli::usageError(app, "--flood-hz must be in (0, 5000]");
  }
  if (o->kinds.empty()) return mader::cli::usageError(app, "--kinds: none given");
  if (const std::string e = mader::sim::resolveClock(&o->epoch, o->rate); !e.empty()) {
    return mader::cli::usageError(app, e);
  }
  return -1;
}

// The writers and what they sent, per kind.
class Hostile {
 public:
  Hostile(const Options& o, mader::dds::Participant& pp)
      : o_(o),
        w_(pp, &mader_msgs_Trajectory_desc, mader::dds::kTrajectoryTopic, durable(&durable_q_)),
        ack_w_(pp, &mader_msgs_Ack_desc, mader::dds::kAckTopic, reliable(&ack_q_)),
        rng_(o.seed) {}

  bool has(const char* kind) const { return o_.kinds.count(kind) > 0; }

  // One round at `now`: every kind but the flood, once.
  void round(double now, uint64_t seq) {
    malformed(now, seq);
    if (has("past")) {
      Raw r(kJunkId + 9, 0, seq, now - 1e6, now - 1e6, 4, far_(rng_), far_(rng_), 1);
      send("past", r);
    }
    if (has("forged")) {
      for (int id : o_.forge_ids) {
        // Parked far away with a sequence number no real sender reaches: if accepted, the
        // others would plan as if agent `id` were elsewhere and ignore its real messages.
        Raw r(id, 0, (uint64_t{1} << 62) + seq, now, now, 4, far_(rng_), far_(rng_), 30);
        send("forged", r);
      }
    }
    if (has("ack")) acks(seq);
  }

  // The flood's messages due up to now.
  void flood(double now, uint64_t seq, double* next_flood) {
    while (*next_flood <= now) {
      *next_flood += 1.0 / o_.flood_hz;
      ++flood_id_;
      Raw r(5000 + flood_id_ % 100, 0, seq * 1000 + flood_id_, now, now, 4, far_(rng_), far_(rng_), 1);
      send("flood", r);
    }
  }

  const std::map<std::string, long>& sent() const { return sent_; }

 private:
  static constexpr int kJunkId = 900;

  static const mader::dds::Qos& durable(mader::dds::Qos* q) {
    mader::dds::setDurableQos(q);
    return *q;
  }
  static const mader::dds::Qos& reliable(mader::dds::Qos* q) {
    mader::dds::setReliableQos(q, 1);
    return *q;
  }

  void send(const std::string& kind, Raw& r) {
    if (w_.write(r.wire())) ++sent_[kind];
  }

  // The kinds that break the message itself (a receiver rejects each on arrival), in the order
  // they are sent: each a hold at (0, 0, 1) under an id of its own, then broken.
  void malformed(double now, uint64_t seq) {
    const double inf = std::numeric_limits<double>::infinity();
    struct Breakage {
      const char* kind;
      int id;
      uint8_t kind_byte;
      double stamp, t0;
      int segments;
      void (*breakIt)(Raw*);
    };
    const Breakage all[] = {
        {"nan", kJunkId, 0, now, now, 4, [](Raw* r) { r->coeffs[5] = std::numeric_limits<double>::quiet_NaN(); }},
        {"inf", kJunkId + 1, 0, inf, now, 4, nullptr},
        {"times", kJunkId + 2, 0, now, now, 4, [](Raw* r) { r->times[2] = r->times[1]; }},
        {"sizes", kJunkId + 3, 0, now, now, 4, [](Raw* r) { r->coeffs.pop_back(); }},
        {"huge", kJunkId + 4, 0, now, now, 5000, nullptr},
        {"kind", kJunkId + 5, 7, now, now, 4, nullptr},
        {"id", -3, 0, now, now, 4, nullptr},
        {"extent", kJunkId + 6, 0, now, now, 4, [](Raw* r) { r->w.half_extent[1] = -1.0; }},
        {"future", kJunkId + 7, 0, now + 1e5, now + 1e5, 4, nullptr},
        {"skew", kJunkId + 8, 0, now, now + 500, 4, nullptr},
    };
    for (const Breakage& b : all) {
      if (!has(b.kind)) continue;
      Raw r(b.id, b.kind_byte, seq, b.stamp, b.t0, b.segments, 0, 0, 1);
      if (b.breakIt != nullptr) b.breakIt(&r);
      send(b.kind, r);
    }
  }

  void sendAck(int from, int to, uint64_t s) {
    mader_msgs_Ack a{};
    a.from = from;
    a.to = to;
    a.seq = s;
    if (ack_w_.write(a)) ++sent_["ack"];
  }

  void acks(uint64_t seq) {
    // If accepted, `to` would commit without `from` having its candidate.
    for (int id : o_.forge_ids)
      for (int to = 0; to < 32; ++to)
        if (to != id) sendAck(id, to, (uint64_t{1} << 62) + seq);
    sendAck(-1, 0, seq);  // bad id
    sendAck(2, 2, seq);   // an acknowledgement of oneself
    sendAck(1, 0, 0);     // of a seq never published
  }

  const Options& o_;
  mader::dds::Qos durable_q_, ack_q_;  // before the writers, which are made with them
  mader::dds::Writer<mader_msgs_Trajectory> w_;
  mader::dds::Writer<mader_msgs_Ack> ack_w_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> far_{200.0, 400.0};
  int flood_id_ = 0;
  std::map<std::string, long> sent_;
};

// Rounds every period, and the flood between them, until stopped or the duration is over.
std::map<std::string, long> run(const Options& o) {
  namespace dds = mader::dds;
  const sim::SimClock clock(o.epoch, o.rate);
  dds::Participant pp(o.domain, o.security);
  Hostile h(o, pp);
  while (g_running && clock.now() < 0.0) clock.sleepFor(std::min(0.05, -clock.now()));
  double next_round = clock.now(), next_flood = clock.now();
  uint64_t seq = 1;
  while (g_running && (o.duration < 0 || clock.now() < o.duration)) {
    const double now = clock.now();
    if (now >= next_round) {
      next_round += o.period;
      ++seq;
      h.round(now, seq);
    }
    if (h.has("flood")) h.flood(now, seq, &next_flood);
    const double until = h.has("flood") ? std::min(next_round, next_flood) : next_round;
    clock.sleepUntil(std::max(until, clock.now() + 1e-4));
  }
  return h.sent();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parseOptions(argc, argv, &o); rc >= 0) return rc;
  mader::cli::stopOnSignals();
  std::map<std::string, long> sent;
  try {
    sent = run(o);
  } catch (const std::exception& ex) {
    std::cerr << "mader-hostile: " << ex.what() << "\n";
    return 1;
  }
  std::cout << nlohmann::json{{"sent", sent}}.dump() << "\n";
  return 0;
}
