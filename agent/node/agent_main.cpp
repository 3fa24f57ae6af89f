// mader-agent: one agent as its own process. Plans with the MADER planner, deconflicts with
// check/recheck, commits by publishing over DDS, flies its committed trajectory exactly
// (perfect tracking) and publishes its state at ~100 Hz and its statistics per iteration.
#include <signal.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "map_boxes.hpp"
#include "mader/commit_ack.hpp"
#include "mader/deconfliction.hpp"
#include "mader/planner.hpp"
#include "mader/standoff.hpp"
#include "mader_dds/clock.hpp"
#include "mader_dds/dds.hpp"
#include "mader_dds/fault_shim.hpp"
#include "mader_dds/wire.hpp"

using namespace mader;

namespace {

std::atomic<bool> g_running{true};
void onSignal(int) { g_running = false; }

// The planner as the runtime uses it: the paper's problem plus a terminal hold of 1.5 s
// (an agent that sits at the end of its plan is not run into by a dynamic obstacle before it
// replans; see docs/runtime.md).
PlannerOptions runtimePlannerOptions() {
  PlannerOptions o;
  o.terminal_hold_s = 1.5;
  return o;
}

// Robust mode holds commits back while acknowledgements are missing (a partition), for up to
// the commit horizon's cap (2 s) and then some: the rest at the end of a plan is kept clear of
// dynamic obstacles for 3 s there (docs/faults-design.md, "Emergency commits").
constexpr double kRobustTerminalHold = 3.0;

struct AgentParams {
  int id = -1;
  Vec3 start = Vec3::Zero(), goal = Vec3::Zero();
  bool has_start = false, has_goal = false;
  uint32_t domain = 0;
  double epoch = 0.0, rate = 1.0, clock_offset = 0.0;
  double alpha = 1.5;          // delta t = alpha (t4 - t1) of the last iteration
  double kappa = 0.4;          // search budget fraction of delta t
  double mu = 0.4;             // optimizer budget fraction of delta t
  double delta_t_min = 0.08;   // s (simulation)
  double delta_t_max = 0.6;    // s
  double goal_tolerance = 0.05;  // m: the plan has arrived when it ends this close to the goal
  double state_hz = 100.0;
  size_t max_map_boxes = 64;
  PlannerOptions planner = runtimePlannerOptions();
  bool hold_configured = false;  // terminal_hold_s came from the configuration file
  // Deconfliction: MADER's check/recheck, or robust mode (candidate, delay check, commit).
  bool robust = false;
  double delta_dc = 0.075;  // s: robust mode's delay-check period; also the "late" threshold
  bool acks = true;         // robust mode: commit only once every live peer acknowledged
  std::vector<int> peers;   // the swarm's other agents, waited for from the first commit on
  // Fault injection on this agent's trajectory traffic (DESIGN.md section 5).
  dds::FaultSpec fault_in;         // received agent trajectories
  dds::FaultSpec fault_obstacles;  // received obstacle predictions
  dds::FaultSpec fault_out;        // own trajectories, before they are written
  uint64_t fault_seed = 1;
  std::vector<dds::Partition> partitions;
  double republish = 0.1;       // s (simulation): period of republishing the own messages; 0 = off
  bool recover = false;         // restarted: resume from the own last committed trajectory
  double recover_timeout = 5.0; // s (wall) to wait for it
  double recover_settle = 2.2;  // s (wall): > the DDS lease duration (2 s, broker-free/config)
};

bool parseVec(const std::string& s, Vec3* v) {
  double x, y, z;
  char c1, c2, extra;
  std::istringstream in(s);
  if (!(in >> x >> c1 >> y >> c2 >> z) || c1 != ',' || c2 != ',' || (in >> extra)) return false;
  *v = Vec3(x, y, z);
  return v->allFinite();
}

Vec3 yamlVec(const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 3) throw std::runtime_error(key + ": expected [x, y, z]");
  return Vec3(n[0].as<double>(), n[1].as<double>(), n[2].as<double>());
}

void loadConfig(const std::string& path, AgentParams* a) {
  YAML::Node root = YAML::LoadFile(path);
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    PlannerOptions& o = a->planner;
    if (k == "num_pol") o.num_pol = v.as<int>();
    else if (k == "radius") o.radius = v.as<double>();
    else if (k == "v_max") o.v_max = yamlVec(v, k);
    else if (k == "a_max") o.a_max = yamlVec(v, k);
    else if (k == "half_extent") o.half_extent = yamlVec(v, k);
    else if (k == "gamma") o.gamma = v.as<double>();
    else if (k == "alloc_factor") o.alloc_factor = v.as<double>();
    else if (k == "omega") o.omega = v.as<double>();
    else if (k == "terminal_hold_s") {
      o.terminal_hold_s = v.as<double>();
      a->hold_configured = true;
    }
    else if (k == "basis") {
      if (!parseBasis(v.as<std::string>(), &o.basis)) throw std::runtime_error("basis: unknown");
    } else if (k == "optimizer") {
      if (!parseOptimizer(v.as<std::string>(), &o.optimizer.kind))
        throw std::runtime_error("optimizer: unknown");
    } else if (k == "alpha") a->alpha = v.as<double>();
    else if (k == "kappa") a->kappa = v.as<double>();
    else if (k == "mu") a->mu = v.as<double>();
    else if (k == "delta_t_min") a->delta_t_min = v.as<double>();
    else if (k == "delta_t_max") a->delta_t_max = v.as<double>();
    else if (k == "goal_tolerance") a->goal_tolerance = v.as<double>();
    else throw std::runtime_error("unknown key '" + k + "'");
  }
}

std::string validateParams(const AgentParams& a) {
  if (a.id < 0 || a.id >= dds::kMaxId) return "--id must be in [0, 1000000)";
  if (!a.has_start || !a.has_goal) return "--start and --goal are required";
  if (a.domain > 230) return "--domain must be in [0, 230]";
  if (!(a.alpha >= 1.0) || !std::isfinite(a.alpha)) return "alpha must be >= 1";
  if (!(a.kappa > 0) || !(a.mu > 0) || !(a.kappa + a.mu < 1.0)) return "need kappa, mu > 0, kappa + mu < 1";
  if (!(a.delta_t_min > 0) || !(a.delta_t_max >= a.delta_t_min)) return "bad delta_t range";
  if (!(a.goal_tolerance > 0)) return "goal_tolerance must be > 0";
  if (!(a.delta_dc >= 0.0) || a.delta_dc > dds::kMaxFaultDelay) return "--delta-dc-ms must be in [0, 60000]";
  for (const dds::FaultSpec* f : {&a.fault_in, &a.fault_obstacles, &a.fault_out}) {
    const std::string fe = f->validate();
    if (!fe.empty()) return "fault: " + fe;
  }
  if (!(a.recover_timeout > 0) || a.recover_timeout > 600) return "--recover-timeout must be in (0, 600]";
  if (!(a.republish >= 0) || a.republish > 60) return "--republish-ms must be in [0, 60000]";
  std::string e = a.planner.validate();
  if (!e.empty()) return "planner: " + e;
  return dds::SimClock(a.epoch, a.rate, a.clock_offset).validate();
}

void usage() {
  std::cerr << "usage: mader-agent --id K --start x,y,z --goal x,y,z [--config agent.yaml]\n"
               "                   [--domain D] [--epoch E] [--rate R] [--clock-offset S]\n"
               "                   [--half-extent x,y,z] [--v-max x,y,z] [--a-max x,y,z]\n"
               "                   [--mode mader|robust] [--delta-dc-ms D] [--no-ack] [--peers IDS]\n"
               "                   [--fault SPEC] [--fault-obstacles SPEC] [--fault-out SPEC]\n"
               "                   [--fault-seed S] [--partition IDS@T0-T1]...\n"
               "                   [--recover] [--recover-timeout S] [--republish-ms P]\n"
               "  SPEC: delay=100ms,jitter=uniform:20ms,loss=0.1,dup=0.05,reorder=0.1:30ms\n";
}

uint8_t outcomeOf(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSuccess: return mader_msgs_OUTCOME_COMMITTED;
    case PlanStatus::kSearchFailed: return mader_msgs_OUTCOME_SEARCH_FAILED;
    case PlanStatus::kOptimizerInfeasible: return mader_msgs_OUTCOME_OPTIMIZER_INFEASIBLE;
    case PlanStatus::kDeadline: return mader_msgs_OUTCOME_DEADLINE;
    case PlanStatus::kInvalidRequest: return mader_msgs_OUTCOME_INVALID;
  }
  return mader_msgs_OUTCOME_INVALID;
}

}  // namespace

int main(int argc, char** argv) {
  AgentParams a;
  std::string config;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string k = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw std::runtime_error("missing value after " + k);
        return argv[++i];
      };
      auto vec = [&](Vec3* v) {
        const std::string s = next();
        if (!parseVec(s, v)) throw std::runtime_error(k + ": expected x,y,z, got '" + s + "'");
      };
      if (k == "--id") a.id = std::stoi(next());
      else if (k == "--start") { vec(&a.start); a.has_start = true; }
      else if (k == "--goal") { vec(&a.goal); a.has_goal = true; }
      else if (k == "--config") config = next();
      else if (k == "--domain") a.domain = static_cast<uint32_t>(std::stoul(next()));
      else if (k == "--epoch") a.epoch = std::stod(next());
      else if (k == "--rate") a.rate = std::stod(next());
      else if (k == "--clock-offset") a.clock_offset = std::stod(next());
      else if (k == "--half-extent") vec(&a.planner.half_extent);
      else if (k == "--v-max") vec(&a.planner.v_max);
      else if (k == "--a-max") vec(&a.planner.a_max);
      else if (k == "--mode") {
        const std::string m = next();
        if (m != "mader" && m != "robust") throw std::runtime_error("--mode: expected mader or robust, got '" + m + "'");
        a.robust = m == "robust";
      }
      else if (k == "--delta-dc-ms") a.delta_dc = std::stod(next()) / 1000.0;
      else if (k == "--no-ack") a.acks = false;
      else if (k == "--peers") {
        const std::string pe = dds::parseIdList(next(), &a.peers);
        if (!pe.empty()) throw std::runtime_error("--peers " + pe);
      }
      else if (k == "--fault" || k == "--fault-obstacles" || k == "--fault-out") {
        dds::FaultSpec* f = k == "--fault" ? &a.fault_in : k == "--fault-out" ? &a.fault_out : &a.fault_obstacles;
        const std::string fe = dds::parseFaultSpec(next(), f);
        if (!fe.empty()) throw std::runtime_error(k + ": " + fe);
      }
      else if (k == "--fault-seed") a.fault_seed = std::stoull(next());
      else if (k == "--partition") {
        dds::Partition p;
        const std::string pe = dds::parsePartition(next(), &p);
        if (!pe.empty()) throw std::runtime_error("--partition: " + pe);
        a.partitions.push_back(p);
      }
      else if (k == "--recover") a.recover = true;
      else if (k == "--republish-ms") a.republish = std::stod(next()) / 1000.0;
      else if (k == "--recover-timeout") a.recover_timeout = std::stod(next());
      else if (k == "--help" || k == "-h") { usage(); return 0; }
      else throw std::runtime_error("unknown argument " + k);
    }
    if (!config.empty()) loadConfig(config, &a);
    if (a.robust && !a.hold_configured) a.planner.terminal_hold_s = kRobustTerminalHold;
    if (a.epoch == 0.0) a.epoch = dds::SimClock::realtimeNow();
    const std::string e = validateParams(a);
    if (!e.empty()) throw std::runtime_error(e);
  } catch (const std::exception& ex) {
    std::cerr << "mader-agent: " << ex.what() << "\n";
    usage();
    return 2;
  }
  signal(SIGINT, onSignal);
  signal(SIGTERM, onSignal);

  try {
    const dds::SimClock clock(a.epoch, a.rate, a.clock_offset);
    dds::Participant pp(a.domain);
    dds::Qos durable, state_q, reliable;
    dds::setDurableQos(&durable);
    dds::setStateQos(&state_q);
    dds::setReliableQos(&reliable, 16);
    dds::Writer<mader_msgs_Trajectory> traj_w(pp, &mader_msgs_Trajectory_desc, dds::kTrajectoryTopic, durable);
    dds::Reader<mader_msgs_Trajectory> traj_r(pp, &mader_msgs_Trajectory_desc, dds::kTrajectoryTopic, durable);
    dds::Writer<mader_msgs_AgentState> state_w(pp, &mader_msgs_AgentState_desc, dds::kStateTopic, state_q);
    dds::Writer<mader_msgs_PlannerStats> stats_w(pp, &mader_msgs_PlannerStats_desc, dds::kStatsTopic, reliable);
    dds::Reader<mader_msgs_Goal> goal_r(pp, &mader_msgs_Goal_desc, dds::kGoalTopic, reliable);
    dds::Reader<mader_msgs_StaticMap> map_r(pp, &mader_msgs_StaticMap_desc, dds::kMapTopic, durable);
    dds::Writer<mader_msgs_Recover> recover_w(pp, &mader_msgs_Recover_desc, dds::kRecoverTopic, reliable);
    dds::Reader<mader_msgs_Recover> recover_r(pp, &mader_msgs_Recover_desc, dds::kRecoverTopic, reliable);
    dds::Qos ack_q;
    dds::setReliableQos(&ack_q, 1);  // keep last per (from, to)
    dds::Writer<mader_msgs_Ack> ack_w(pp, &mader_msgs_Ack_desc, dds::kAckTopic, ack_q);
    dds::Reader<mader_msgs_Ack> ack_r(pp, &mader_msgs_Ack_desc, dds::kAckTopic, ack_q);

    std::mutex mu;  // guards everything below that both threads touch
    TrajectoryStore store(a.id);
    dds::RejectCounters rejects;
    PiecewisePolynomial committed = holdTrajectory(a.start, clock.now(), 1.0);
    Vec3 goal = a.goal;
    std::unique_ptr<octomap::OcTree> map;
    uint8_t status = mader_msgs_STATUS_FLYING;
    uint64_t seq = 0;
    dds::TrajectoryEncoder enc;
    // Fault injection: one shim per topic and direction, each with a seed of its own.
    dds::FaultShim shim_in(a.fault_in, dds::deriveSeed(a.fault_seed, a.id, 0));
    dds::FaultShim shim_obst(a.fault_obstacles, dds::deriveSeed(a.fault_seed, a.id, 1));
    dds::FaultShim shim_out(a.fault_out, dds::deriveSeed(a.fault_seed, a.id, 2));
    dds::DelayQueue<StoredTrajectory> in_queue;
    dds::DelayQueue<dds::TrajectoryMsg> out_queue;
    // The acknowledged commit: acknowledgements of the own candidates pass through a shim of
    // their own with the incoming spec (they are inter-agent messages too).
    dds::FaultShim shim_ack(a.fault_in, dds::deriveSeed(a.fault_seed, a.id, 3));
    dds::DelayQueue<dds::AckMsg> ack_queue;
    AckTracker acks;
    for (int p : a.peers)
      if (p != a.id) acks.ack(p, 0);  // known members: waited for once they are heard from
    dds::SenderBinding ack_binding;  // which writer owns which id on the acknowledgement topic
    uint64_t acks_sent = 0, acks_rejected = 0;
    // Whether the link from agent `from` to this one is cut by a partition at `now`.
    auto partitioned = [&](int from, double now) {
      for (const dds::Partition& p : a.partitions)
        if (p.cuts(from, a.id, now)) return true;
      return false;
    };
    // The last committed trajectory and the pending candidate, as published: republished
    // every a.republish seconds, unchanged (same seq), for receivers that lost them.
    std::optional<dds::TrajectoryMsg> last_committed, pending_candidate;
    // Acknowledges candidate `seq` of agent `to` (held in the store), with the seq of the own
    // last committed trajectory. Called under mu.
    auto sendAck = [&](int to, uint64_t seq) {
      dds::AckMsg m;
      m.from = a.id;
      m.to = to;
      m.seq = seq;
      m.committed_seq = last_committed ? last_committed->seq : 0;
      ack_w.write(dds::encode(m));
      ++acks_sent;
    };
    uint32_t late = 0, cut = 0;
    // Recovery after a restart: the own last committed trajectory, relayed by the others.
    bool recovering = a.recover, recovered = false;
    dds::TrajectoryMsg own_last;
    dds::SenderBinding binding;  // which writer owns which id
    dds_instance_handle_t own_writer = 0;
    dds_get_instance_handle(traj_w.get(), &own_writer);

    // Writes (or, with an outgoing fault, schedules) one of the agent's own messages. Called
    // under mu.
    auto sendOwn = [&](const dds::TrajectoryMsg& m, dds::TrajectoryEncoder& e) {
      if (a.fault_out.none()) {
        traj_w.write(e.encode(m));
        return;
      }
      for (double t : shim_out.schedule(clock.now())) out_queue.push(t, m);
    };
    auto publishOwn = [&](const PiecewisePolynomial& traj, bool is_committed, double stamp) {
      dds::TrajectoryMsg m;
      m.id = a.id;
      m.kind = dds::Kind::kAgent;
      m.committed = is_committed;
      m.seq = ++seq;
      m.stamp = stamp;
      m.half_extent = a.planner.half_extent;
      m.traj = traj;
      sendOwn(m, enc);
      if (is_committed) {
        last_committed = std::move(m);
        pending_candidate.reset();
      } else {
        pending_candidate = std::move(m);
      }
    };

    // Receiving side: validates every sample, passes it through the fault shim, stores it and
    // bumps the arrival counter when it is delivered.
    std::thread receiver([&] {
      dds::WaitSet ws(pp);
      ws.attachReader(traj_r.get());
      ws.attachReader(goal_r.get());
      ws.attachReader(map_r.get());
      ws.attachReader(recover_r.get());
      ws.attachReader(ack_r.get());
      dds::TrajectoryEncoder relay_enc;
      double next_republish = clock.now() + a.republish;
      while (g_running) {
        double next_release;
        {
          std::lock_guard<std::mutex> lock(mu);
          next_release = std::min({in_queue.nextRelease(), out_queue.nextRelease(), ack_queue.nextRelease()});
          if (a.republish > 0) next_release = std::min(next_release, next_republish);
        }
        const double wait_s = std::clamp((next_release - clock.now()) / a.rate, 2e-4, 0.05);
        ws.wait(wait_s);
        const double now = clock.now();
        traj_r.take([&](const mader_msgs_Trajectory& w, const dds_sample_info_t& info) {
          if (!info.valid_data) return;
          dds::TrajectoryMsg m;
          const dds::Reject r = dds::decode(w, &m);
          std::lock_guard<std::mutex> lock(mu);
          if (r != dds::Reject::kNone) {
            rejects.add(r);
            return;
          }
          const bool agent = m.kind == dds::Kind::kAgent;
          if (agent && m.id == a.id) {
            // Our own, relayed after a restart (or echoed back): the newest committed one is
            // where the vehicle is.
            if (recovering && m.committed && (!recovered || m.seq > own_last.seq)) {
              own_last = std::move(m);
              recovered = true;
            } else if (!recovering && info.publication_handle != own_writer && m.seq > seq) {
              rejects.add(dds::Reject::kForged);  // someone else speaking for this agent
            }
            return;
          }
          const OtherTrajectory::Kind kind =
              agent ? OtherTrajectory::Kind::kAgent : OtherTrajectory::Kind::kDynamicObstacle;
          // Already held (a relay for a restarted agent, or a duplicate): nothing new. A copy
          // of a held candidate is acknowledged again (the first acknowledgement may be lost).
          const StoredTrajectory* held = store.find(kind, m.id, m.committed);
          if (held != nullptr && held->seq >= m.seq) {
            if (agent && !m.committed && held->seq == m.seq && !partitioned(m.id, now))
              sendAck(m.id, m.seq);
            return;
          }
          const dds::Reject ra = dds::admit(m, now, info.publication_handle, &binding,
                                            [&](uint64_t h) { return traj_r.writerAlive(h); });
          if (ra != dds::Reject::kNone) {
            rejects.add(ra);
            return;
          }
          if (agent && partitioned(m.id, now)) {
            ++cut;
            return;
          }
          StoredTrajectory s;
          s.id = m.id;
          s.kind = kind;
          s.committed = m.committed;
          s.seq = m.seq;
          s.stamp = m.stamp;
          s.half_extent = m.half_extent;
          s.traj = std::move(m.traj);
          dds::FaultShim& shim = agent ? shim_in : shim_obst;
          if (shim.spec().none()) {
            in_queue.push(now, std::move(s));
          } else {
            for (double t : shim.schedule(now)) in_queue.push(t, s);
          }
        });
        {
          std::lock_guard<std::mutex> lock(mu);
          in_queue.popReady(now, [&](StoredTrajectory s) {
            s.recv = now;
            // Late: delivered more than delta_DC after its stamp (the run's messages only, not
            // the holds agents publish while they start up).
            // Counted once per message that is new to the store (not for copies: duplicates,
            // republished copies of what is already held).
            const bool agent = s.kind == OtherTrajectory::Kind::kAgent;
            const bool is_late = agent && s.stamp >= 0.0 && now - s.stamp > a.delta_dc;
            const int id = s.id;
            const uint64_t sq = s.seq;
            const bool candidate = agent && !s.committed;
            if (store.insert(std::move(s)) == TrajectoryStore::Insert::kStored && is_late) ++late;
            if (candidate) {
              const StoredTrajectory* held = store.find(OtherTrajectory::Kind::kAgent, id, false);
              if (held != nullptr && held->seq == sq) sendAck(id, sq);
            }
          });
          ack_queue.popReady(now, [&](const dds::AckMsg& m) { acks.ack(m.from, m.seq, m.committed_seq); });
          out_queue.popReady(now, [&](dds::TrajectoryMsg m) { traj_w.write(relay_enc.encode(m)); });
          if (a.republish > 0 && now >= next_republish) {
            next_republish = now + a.republish;
            if (last_committed) sendOwn(*last_committed, relay_enc);
            if (pending_candidate) sendOwn(*pending_candidate, relay_enc);
          }
        }
        ack_r.take([&](const mader_msgs_Ack& w, const dds_sample_info_t& info) {
          if (!info.valid_data) return;
          dds::AckMsg m;
          const dds::Reject r = dds::decode(w, &m);
          std::lock_guard<std::mutex> lock(mu);
          if (r != dds::Reject::kNone) {
            rejects.add(r);
            ++acks_rejected;
            return;
          }
          if (m.to != a.id) {
            // Between two others: its sender runs the protocol, so it is a peer to wait for
            // (an agent that restarts learns whom to wait for before its first commit). Not a
            // binding: a forger's acknowledgement to another agent cannot be told from a real
            // one here, and would at worst make this agent wait for a real agent.
            if (m.from != a.id) acks.ack(m.from, 0);
            return;
          }
          // Of a seq this agent has not published yet, or from a second live writer for the
          // id: forged.
          if (m.seq > seq || !ack_binding.accept(dds::Kind::kAgent, m.from, info.publication_handle,
                                                 [&](uint64_t h) { return ack_r.writerAlive(h); })) {
            rejects.add(dds::Reject::kForged);
            ++acks_rejected;
            return;
          }
          if (partitioned(m.from, now)) {
            ++cut;
            return;
          }
          if (shim_ack.spec().none()) {
            ack_queue.push(now, m);
          } else {
            for (double t : shim_ack.schedule(now)) ack_queue.push(t, m);
          }
        });
        recover_r.take([&](const mader_msgs_Recover& w, const dds_sample_info_t& info) {
          if (!info.valid_data || w.id < 0 || w.id >= dds::kMaxId || w.id == a.id) return;
          std::lock_guard<std::mutex> lock(mu);
          const StoredTrajectory* s = store.find(OtherTrajectory::Kind::kAgent, w.id, true);
          if (s == nullptr) return;
          dds::TrajectoryMsg m;
          m.id = s->id;
          m.kind = dds::Kind::kAgent;
          m.committed = true;
          m.seq = s->seq;
          m.stamp = s->stamp;
          m.half_extent = s->half_extent;
          m.traj = s->traj;
          traj_w.write(relay_enc.encode(m));
        });
        goal_r.take([&](const mader_msgs_Goal& w, const dds_sample_info_t& info) {
          dds::GoalMsg g;
          if (!info.valid_data || dds::decode(w, &g) != dds::Reject::kNone || g.id != a.id) return;
          std::lock_guard<std::mutex> lock(mu);
          goal = g.goal;
          status = mader_msgs_STATUS_FLYING;
        });
        map_r.take([&](const mader_msgs_StaticMap& w, const dds_sample_info_t& info) {
          if (!info.valid_data) return;
          std::vector<uint8_t> bytes(w.data._buffer, w.data._buffer + w.data._length);
          std::unique_ptr<octomap::OcTree> tree;
          const std::string e = node::readOctree(bytes, &tree);
          std::lock_guard<std::mutex> lock(mu);
          if (!e.empty()) {
            rejects.add(dds::Reject::kBadSizes);
            return;
          }
          map = std::move(tree);
        });
      }
    });

    if (a.recover) {
      // The vehicle kept flying the last committed trajectory while this process was down:
      // take it back from the others (every agent keeps it as a constraint) and go on from it.
      const auto w_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.recover_timeout);
      uint64_t nonce = 0;
      bool got = false;
      while (g_running && std::chrono::steady_clock::now() < w_end) {
        mader_msgs_Recover q{};
        q.id = a.id;
        q.nonce = ++nonce;
        recover_w.write(q);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        std::lock_guard<std::mutex> lock(mu);
        if (recovered) {
          got = true;
          break;
        }
      }
      // Replies may still be on their way: give them a moment, the newest wins.
      if (got) std::this_thread::sleep_for(std::chrono::milliseconds(200));
      bool ok = false;
      {
        std::lock_guard<std::mutex> lock(mu);
        recovering = false;
        ok = recovered;
        if (ok) {
          committed = own_last.traj;
          seq = own_last.seq;  // what comes next must be newer than what the others hold
          last_committed = own_last;
        }
      }
      if (!ok) {
        std::cerr << "mader-agent " << a.id << ": --recover: no committed trajectory of agent "
                  << a.id << " found on DDS within " << a.recover_timeout << " s\n";
        g_running = false;
        receiver.join();
        return 1;
      }
      std::cerr << "mader-agent " << a.id << ": recovered committed trajectory seq " << seq
                << " (stamp " << own_last.stamp << ")\n";
      // The others take this process's writer as the owner of the id only once the crashed
      // one's lease has expired (SenderBinding): until then the vehicle keeps flying what it
      // had committed, and nothing new is committed.
      const auto settle = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.recover_settle);
      while (g_running && std::chrono::steady_clock::now() < settle)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    } else {
      std::lock_guard<std::mutex> lock(mu);
      publishOwn(committed, true, committed.startTime());
    }

    // State at ~100 Hz from the committed trajectory (perfect tracking).
    std::thread publisher([&] {
      const auto period = std::chrono::duration<double>(1.0 / a.state_hz);
      while (g_running) {
        dds::StateMsg s;
        {
          std::lock_guard<std::mutex> lock(mu);
          s.t = clock.now();
          s.p = committed.position(s.t);
          s.v = committed.velocity(s.t);
          s.a = committed.acceleration(s.t);
          s.goal = goal;
          s.status = status;
        }
        s.id = a.id;
        state_w.write(dds::encode(s));
        std::this_thread::sleep_for(period);
      }
    });

    Planner planner(a.planner);
    SeparatorLP check_lp;
    // The run starts at simulation time 0 for everyone; until then the agent only holds.
    while (g_running && clock.now() < 0.0) clock.sleepFor(std::min(0.05, -clock.now()));
    double last_iteration = a.delta_t_min / a.alpha;
    uint64_t iteration = 0;
    // Robust mode: the start point A lies beyond the delay check and the acknowledgements.
    CommitHorizon horizon(a.delta_dc);
    std::vector<double> ack_waits;  // s: publication of a committed candidate to its last acknowledgement
    int conflicts_in_a_row = 0;     // candidates abandoned in the delay check since the last commit
    StandoffMonitor standoff;       // right-hand detour out of face-to-face standoffs
    std::mt19937_64 backoff_rng(dds::deriveSeed(a.fault_seed, a.id, 4));
    std::uniform_real_distribution<double> backoff_u(0.0, 1.0);
    // A peer whose acknowledgement a commit waits for: an agent this one plans around whose
    // acknowledgement writer (or, before it has acknowledged anything to this agent, its
    // trajectory writer) is alive; a crashed one is waited for until its lease expires.
    // Called under mu.
    auto ackAlive = [&](int peer) {
      if (store.find(OtherTrajectory::Kind::kAgent, peer, true) == nullptr) return false;
      const uint64_t h = ack_binding.owner(dds::Kind::kAgent, peer);
      if (h != 0) return ack_r.writerAlive(h);
      const uint64_t t = binding.owner(dds::Kind::kAgent, peer);
      return t != 0 && traj_r.writerAlive(t);
    };
    // An acknowledgement counts once the acknowledger's committed trajectory it names is in
    // the store (AckTracker). Called under mu.
    auto holdsCommitted = [&](int peer, uint64_t committed_seq) {
      const StoredTrajectory* s = store.find(OtherTrajectory::Kind::kAgent, peer, true);
      return committed_seq == 0 || (s != nullptr && s->seq >= committed_seq);
    };
    long emergencies = 0;
    using Wall = std::chrono::steady_clock;
    while (g_running) {
      const double t1 = clock.now();
      PlanRequest req;
      Vec3 g;
      long c0 = 0;
      {
        std::lock_guard<std::mutex> lock(mu);
        g = goal;
        const Vec3 p_end = committed.position(committed.endTime());
        // Arrived: the committed plan ends on the goal; stop replanning once it is flown.
        if ((p_end - g).norm() < a.goal_tolerance) {
          if (t1 >= committed.endTime()) status = mader_msgs_STATUS_GOAL;
        }
      }
      if (status == mader_msgs_STATUS_GOAL ||
          (committed.position(committed.endTime()) - g).norm() < a.goal_tolerance) {
        clock.sleepFor(0.05);
        continue;
      }
      const double delta_t = std::clamp(a.alpha * last_iteration, a.delta_t_min, a.delta_t_max);
      // Robust mode: a dynamic obstacle predicted to hit the committed trajectory soon makes
      // this iteration an emergency one: its start point lies only delta_DC ahead, and its
      // candidate is committed at the deadline even if acknowledgements are missing
      // (docs/faults-design.md, "Emergency commits").
      bool threat = false;
      if (a.robust && a.acks) {
        std::vector<StoredTrajectory> held;
        {
          std::lock_guard<std::mutex> lock(mu);
          held = store.arrivedSince(0);
        }
        threat = !clearOfObstacles(committed, a.planner.half_extent, held, t1,
                                   t1 + delta_t + a.delta_dc + a.planner.terminal_hold_s,
                                   a.planner.gamma, &check_lp);
      }
      const double dc = a.robust ? (threat ? a.delta_dc : horizon.value()) : 0.0;
      const double t_a = t1 + delta_t + dc;
      {
        std::lock_guard<std::mutex> lock(mu);
        req.t_in = t_a;
        req.p = committed.position(t_a);
        req.v = committed.velocity(t_a);
        req.a = committed.acceleration(t_a);
        req.others = store.snapshot();
        c0 = store.arrivals();
        if (map) {
          req.static_boxes = node::boxesNear(*map, req.p, a.planner.radius + 1.0, a.max_map_boxes);
        }
      }
      req.terminal_goal = standoff.planningGoal(g);
      req.search_budget_s = a.kappa * delta_t / a.rate;
      req.optimizer_budget_s = a.mu * delta_t / a.rate;
      const auto w0 = Wall::now();
      const PlanResult res = planner.plan(req);
      dds::StatsMsg st;
      st.id = a.id;
      st.iteration = ++iteration;
      st.search_ms = res.search_ms;
      st.opt_ms = res.opt_ms;
      st.delta_t = delta_t;
      st.outcome = outcomeOf(res.status);
      st.mode = a.robust ? 1 : 0;
      double t4 = clock.now();
      if (res.status == PlanStatus::kSuccess) {
        // Check everything stored since the snapshot against the new plan, then recheck.
        const auto wc = Wall::now();
        long c_seen = 0;  // the counter the recheck compared against
        auto arrivals = [&] {
          std::lock_guard<std::mutex> lock(mu);
          return store.arrivals();
        };
        auto storedSince = [&](long c) {
          std::lock_guard<std::mutex> lock(mu);
          return store.arrivedSince(c);
        };
        const CommitDecision d = checkAndRecheck(
            c0, res.trajectory, a.planner.half_extent, a.planner.gamma, &check_lp,
            [&] {
              c_seen = arrivals();
              return c_seen;
            },
            storedSince);
        st.check_ms = std::chrono::duration<double, std::milli>(Wall::now() - wc).count();
        bool ok = d == CommitDecision::kCommit;
        if (d == CommitDecision::kCheckFailed) st.outcome = mader_msgs_OUTCOME_CHECK_FAILED;
        if (d == CommitDecision::kRecheckFailed) st.outcome = mader_msgs_OUTCOME_RECHECK_FAILED;
        std::unique_lock<std::mutex> lock(mu);
        // Publishing happens under the receiver's lock: a trajectory that arrived between the
        // recheck and here is caught as well (the window of the paper's recheck is closed).
        if (ok && store.arrivals() != c_seen) {
          ok = false;
          st.outcome = mader_msgs_OUTCOME_RECHECK_FAILED;
        }
        const double t_pub = clock.now();
        t4 = t_pub;
        st.total_ms = std::chrono::duration<double, std::milli>(Wall::now() - w0).count();
        if (ok && t_pub + dc >= t_a) {
          ok = false;
          st.outcome = mader_msgs_OUTCOME_OVER_BUDGET;
        }
        if (ok && !a.robust) {
          committed = joinAt(committed, t_pub, res.trajectory);
          publishOwn(committed, true, t_pub);
          standoff.committed(t_pub, req.p, res.trajectory.position(res.trajectory.endTime()), g);
        } else if (ok) {
          // Robust mode: publish the candidate, check it against everything that arrives for
          // delta_DC and until every live peer has acknowledged it, and commit only then.
          publishOwn(joinAt(committed, t_pub, res.trajectory), false, t_pub);
          const uint64_t cand_seq = seq;
          lock.unlock();
          double t_acked = -1.0;  // when the last acknowledgement was in
          auto ready = [&] {
            if (!a.acks) return true;
            std::lock_guard<std::mutex> l(mu);
            const bool all = acks.complete(cand_seq, ackAlive, holdsCommitted);
            if (all && t_acked < 0) t_acked = clock.now();
            return all;
          };
          long c_last = c_seen;
          // The commit must come before t_A, where the candidate leaves the committed path
          // (a commit later than that is over budget, below).
          const double t_deadline = std::max(t_a - 0.01, t_pub + a.delta_dc);
          const CommitDecision dd = delayCheck(
              c_seen, res.trajectory, a.planner.half_extent, a.planner.gamma, &check_lp,
              t_pub + a.delta_dc, t_deadline, ready, [&] { return clock.now(); },
              [&](double s) { clock.sleepFor(s); }, arrivals, storedSince, &c_last);
          lock.lock();
          bool emergency = false;
          if (dd == CommitDecision::kAckMissing) {
            horizon.missed();
            // Nothing in conflict arrived: with an obstacle about to hit, commit anyway.
            emergency = threat && delayCheckTail(res.trajectory, a.planner.half_extent,
                                                 a.planner.gamma, &check_lp,
                                                 store.arrivedSince(c_last));
            ok = emergency;
            st.outcome = emergency ? mader_msgs_OUTCOME_EMERGENCY_COMMIT : mader_msgs_OUTCOME_ACK_MISSING;
          } else if (dd != CommitDecision::kCommit ||
                     !delayCheckTail(res.trajectory, a.planner.half_extent, a.planner.gamma,
                                     &check_lp, store.arrivedSince(c_last))) {
            ok = false;
            st.outcome = mader_msgs_OUTCOME_DELAY_CHECK_FAILED;
          }
          const double t_c = clock.now();
          if (ok && t_c >= t_a) {
            ok = false;
            st.outcome = mader_msgs_OUTCOME_OVER_BUDGET;
          }
          if (ok && emergency) ++emergencies;
          if (ok && a.acks && !emergency) {
            horizon.committed(t_acked - t_pub);
            ack_waits.push_back(t_acked - t_pub);
          }
          // An abandoned candidate is not republished (the others that have it keep it as a
          // constraint until the next commit, which is only conservative).
          if (!ok) pending_candidate.reset();
          if (ok && g_running) {
            committed = joinAt(committed, t_c, res.trajectory);
            publishOwn(committed, true, t_c);
            standoff.committed(t_c, req.p, res.trajectory.position(res.trajectory.endTime()), g);
          }
        }
      }
      // Computation of the iteration: search, optimization and check (robust mode's wait
      // for delta_DC is not computation).
      if (res.status != PlanStatus::kSuccess)
        st.total_ms = std::chrono::duration<double, std::milli>(Wall::now() - w0).count();
      st.t = clock.now();
      {
        std::lock_guard<std::mutex> lock(mu);
        st.rejected = static_cast<uint32_t>(rejects.total());
        st.late = late;
        const dds::FaultCounters& ci = shim_in.counters();
        const dds::FaultCounters& co = shim_out.counters();
        const dds::FaultCounters& cb = shim_obst.counters();
        const dds::FaultCounters& ca = shim_ack.counters();
        st.fault_handed = static_cast<uint32_t>(ci.handed + co.handed + cb.handed + ca.handed);
        st.fault_dropped = static_cast<uint32_t>(ci.dropped + co.dropped + cb.dropped + ca.dropped + cut);
        auto delayed = [](const dds::FaultShim& f) {
          const dds::FaultSpec& sp = f.spec();
          const bool delays = sp.delay_s > 0 || sp.jitter.kind != dds::JitterKind::kNone || sp.reorder > 0;
          return delays ? f.counters().delivered : 0;
        };
        st.fault_delayed = static_cast<uint32_t>(delayed(shim_in) + delayed(shim_out) +
                                                 delayed(shim_obst) + delayed(shim_ack));
        st.fault_duplicated = static_cast<uint32_t>(ci.duplicated + co.duplicated + cb.duplicated + ca.duplicated);
      }
      stats_w.write(dds::encode(st));
      // delta t follows the planning and checking time (t4 - t1), not the delay check's wait.
      last_iteration = std::max(t4 - t1, 1e-3);
      // Pace: at most one iteration per delta_t_min of simulation time, so that many agents
      // share the cores.
      double next = t1 + a.delta_t_min;
      // Robust mode: a candidate abandoned for a conflict that arrived during the delay check
      // backs off for a random while (conflictBackoff), so that two agents stuck face to face
      // do not abandon their candidates against each other forever.
      if (st.outcome == mader_msgs_OUTCOME_DELAY_CHECK_FAILED) {
        ++conflicts_in_a_row;
        next = std::max(next, clock.now() + conflictBackoff(conflicts_in_a_row, horizon.value(),
                                                            backoff_u(backoff_rng)));
      } else if (st.outcome == mader_msgs_OUTCOME_COMMITTED ||
                 st.outcome == mader_msgs_OUTCOME_EMERGENCY_COMMIT) {
        conflicts_in_a_row = 0;
      }
      while (g_running && clock.now() < next) clock.sleepFor(std::min(0.05, next - clock.now()));
    }
    {
      std::lock_guard<std::mutex> lock(mu);
      status = mader_msgs_STATUS_STOPPED;
    }
    receiver.join();
    publisher.join();
    dds::StateMsg s;
    s.id = a.id;
    s.t = clock.now();
    s.p = committed.position(s.t);
    s.status = mader_msgs_STATUS_STOPPED;
    state_w.write(dds::encode(s));
    const std::string rej = rejects.summary();
    if (!rej.empty()) std::cerr << "mader-agent " << a.id << ": rejected samples: " << rej << "\n";
    if (!a.fault_in.none()) std::cerr << "mader-agent " << a.id << ": fault in: " << shim_in.summary() << "\n";
    if (!a.fault_out.none()) std::cerr << "mader-agent " << a.id << ": fault out: " << shim_out.summary() << "\n";
    if (emergencies > 0) {
      std::cerr << "mader-agent " << a.id << ": emergency commits " << emergencies << "\n";
    }
    if (standoff.detours() > 0) {
      std::cerr << "mader-agent " << a.id << ": standoff detours " << standoff.detours() << "\n";
    }
    if (a.robust && a.acks) {
      std::sort(ack_waits.begin(), ack_waits.end());
      auto pct = [&](double q) {
        return ack_waits.empty() ? 0.0 : 1e3 * ack_waits[static_cast<size_t>(q * (ack_waits.size() - 1))];
      };
      std::cerr << "mader-agent " << a.id << ": acknowledgements sent " << acks_sent << ", peers "
                << acks.members() << ", rejected " << acks_rejected << ", wait for the last one median " << pct(0.5) << " ms, p95 "
                << pct(0.95) << " ms over " << ack_waits.size() << " commits\n";
    }
  } catch (const std::exception& ex) {
    std::cerr << "mader-agent " << a.id << ": " << ex.what() << "\n";
    return 1;
  }
  return 0;
}
