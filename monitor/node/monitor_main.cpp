// mader-monitor: observes a run over DDS, checks safety independently of the agents (from what
// they committed to and flew, and the obstacles' true motion from the scenario), decides when
// the run is over, and writes DIR/run.jsonl and DIR/report.json.
#include <signal.h>
#include <sys/stat.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "mader_cli/cli.hpp"
#include "mader_sim/clock.hpp"
#include "mader_dds/dds.hpp"
#include "mader_dds/wire.hpp"
#include "mader_monitor/flown.hpp"
#include "mader_monitor/metrics.hpp"
#include "mader_monitor/run_log.hpp"
#include "mader_scenario/scenario.hpp"
#include "mader_cli/stop.hpp"

using namespace mader;
using nlohmann::json;

namespace {
namespace sim = mader::sim;
std::atomic<bool>& g_running = mader::cli::stopFlag();

// The run log's spelling of a wire status; false for a value the wire does not define.
bool statusOf(uint8_t wire, monitor::AgentStatus* out) {
  switch (wire) {
    case mader_msgs_STATUS_WAITING: *out = monitor::AgentStatus::kWaiting; return true;
    case mader_msgs_STATUS_FLYING: *out = monitor::AgentStatus::kFlying; return true;
    case mader_msgs_STATUS_GOAL: *out = monitor::AgentStatus::kGoal; return true;
    case mader_msgs_STATUS_STOPPED: *out = monitor::AgentStatus::kStopped; return true;
  }
  return false;
}


// --- the command line ------------------------------------------------------------------------

struct Options {
  std::string path, out_dir;
  uint32_t domain = 0;
  double epoch = 0.0, rate = 1.0, timeout = -1.0, progress = 1.0;
  dds::Security security;
  std::vector<std::string> kill_texts, restart_texts;
};

void addOptions(CLI::App& app, Options* o) {
  app.add_option("--scenario", o->path, "the scenario file (docs/scenarios.md)")
      ->type_name("S.yaml")
      ->required();
  app.add_option("--out", o->out_dir, "folder for run.jsonl and report.json")
      ->type_name("DIR")
      ->required();
  cli::addInteger(app, "--domain", &o->domain, "DDS domain");
  app.add_option(
         "--security", o->security.dir,
         "DDS Security: folder of the credentials (launcher/mader credentials); the monitor "
         "is identity 'monitor' and takes agent k's messages only from agent k's partition")
      ->type_name("DIR");
  cli::addNumber(app, "--epoch", &o->epoch, "simulation time 0 (unix s; 0: now)");
  cli::addNumber(app, "--rate", &o->rate, "simulation seconds per second");
  cli::addNumber(app, "--timeout", &o->timeout, "s of simulation time (<= 0: the scenario's)");
  cli::addNumber(app, "--progress", &o->progress, "s between progress lines (<= 0: none)");
  // The kill and restart schedule of the run (swap.sh passes its own): collisions that involve
  // an agent while it is dead are counted apart in report.json (safety.dead_agent_events).
  app.add_option("--kill", o->kill_texts, "agent ID is killed at simulation time T (repeatable)")
      ->type_name("ID@T");
  app.add_option("--restart", o->restart_texts,
                 "agent ID is restarted at simulation time T (repeatable)")
      ->type_name("ID@T");
}

// What the command line and the scenario file make of the run.
struct Setup {
  scenario::Scenario sc;
  monitor::MetricsOptions metrics_options;
  std::vector<monitor::LifeEvent> kills, restarts;
};

// The kill and restart schedule as dead windows; -1 when it is valid, else the exit code.
int readSchedule(CLI::App& app, const Options& o, Setup* s) {
  for (int pass = 0; pass < 2; ++pass) {
    for (const std::string& t : pass == 0 ? o.kill_texts : o.restart_texts) {
      monitor::LifeEvent e;
      if (const std::string err = monitor::parseLifeEvent(t, &e); !err.empty()) {
        return cli::usageError(app, (pass == 0 ? "--kill " : "--restart ") + err);
      }
      (pass == 0 ? s->kills : s->restarts).push_back(e);
    }
  }
  if (const std::string err = monitor::deadWindows(s->kills, s->restarts, &s->metrics_options.dead);
      !err.empty()) {
    return cli::usageError(app, "--kill/--restart: " + err);
  }
  return -1;
}

// The schedule, the scenario, the timeout and the clock; -1 when all are valid, else the exit
// code. A timeout <= 0 becomes the scenario's; epoch 0 becomes now.
int prepare(CLI::App& app, Options* o, Setup* s) {
  if (const int rc = readSchedule(app, *o, s); rc >= 0) return rc;
  if (const std::string e = scenario::loadScenario(o->path, &s->sc); !e.empty()) {
    std::cerr << "mader-monitor: " << o->path << ": " << e << "\n";
    return 2;
  }
  for (const monitor::DeadWindow& w : s->metrics_options.dead) {
    bool known = false;
    for (const auto& a : s->sc.agents) known = known || a.id == w.agent_id;
    if (!known) {
      return cli::usageError(app, "--kill/--restart: no agent " + std::to_string(w.agent_id) +
                                      " in the scenario");
    }
  }
  if (o->timeout <= 0.0) o->timeout = s->sc.timeout;
  if (!std::isfinite(o->timeout) || o->timeout > 1e5) return cli::usageError(app, "bad --timeout");
  if (const std::string ce = sim::resolveClock(&o->epoch, o->rate); !ce.empty()) {
    return cli::usageError(app, ce);
  }
  return -1;
}

// --- wire samples as run log records ---------------------------------------------------------

// An admitted agent trajectory, received at `recv`, as the log's record: the sample whole.
monitor::TrajectoryRecord trajectoryRecordOf(const mader::TrajectorySample& m, double recv) {
  monitor::TrajectoryRecord rec;
  static_cast<mader::TrajectorySample&>(rec) = m;
  rec.recv = recv;
  return rec;
}

monitor::StatsRecord statsRecordOf(const dds::StatsMsg& s) {
  monitor::StatsRecord rec;
  rec.id = s.id;
  rec.iteration = s.iteration;
  rec.t = s.t;
  rec.search_ms = s.search_ms;
  rec.opt_ms = s.opt_ms;
  rec.check_ms = s.check_ms;
  rec.total_ms = s.total_ms;
  rec.cpu_ms = s.cpu_ms;
  rec.delta_t = s.delta_t;
  rec.outcome = dds::outcomeName(s.outcome);
  rec.rejected = s.rejected;
  rec.late = s.late;
  rec.mode = s.mode ? monitor::PlannerMode::kRobust : monitor::PlannerMode::kMader;
  rec.fault_handed = s.fault_handed;
  rec.fault_dropped = s.fault_dropped;
  rec.fault_delayed = s.fault_delayed;
  rec.fault_duplicated = s.fault_duplicated;
  return rec;
}

// --- the run as it goes on -------------------------------------------------------------------

// The QoS of the monitor's readers (set before the readers are made from them).
struct ReaderQos {
  ReaderQos() {
    dds::setDurableQos(&durable);
    dds::setStateQos(&state);
    dds::setReliableQos(&reliable, 256);
  }
  dds::Qos durable, state, reliable;
};

// The monitor's three subscriptions and the wait set over them.
struct Subscriptions {
  explicit Subscriptions(dds::Participant& pp)
      : traj(pp, &mader_msgs_Trajectory_desc, dds::kTrajectoryTopic, qos.durable),
        state(pp, &mader_msgs_AgentState_desc, dds::kStateTopic, qos.state),
        stats(pp, &mader_msgs_PlannerStats_desc, dds::kStatsTopic, qos.reliable),
        ws(pp) {
    ws.attachReader(traj.get());
    ws.attachReader(state.get());
    ws.attachReader(stats.get());
  }
  ReaderQos qos;
  dds::Reader<mader_msgs_Trajectory> traj;
  dds::Reader<mader_msgs_AgentState> state;
  dds::Reader<mader_msgs_PlannerStats> stats;
  dds::WaitSet ws;
};

// What the monitor keeps of the run while it goes on, and what it makes of each sample. Every
// admitted sample is written to the log as it is taken.
class RunState {
 public:
  RunState(const scenario::Scenario& sc, double rate, monitor::RunLogWriter* log)
      : sc_(sc), rate_(rate), log_(*log), committed_(n()), last_state_(n()), seen_(n(), false),
        latest_stamp_(n(), -INFINITY), latest_(n()) {
    for (size_t i = 0; i < n(); ++i) index_of_[sc.agents[i].id] = i;
  }

  // Takes what each reader has; `secure`: senders are checked against their partitions.
  void takeAll(Subscriptions& subs, bool secure, double now) {
    subs.traj.take([&](const mader_msgs_Trajectory& w, const dds_sample_info_t& info) {
      if (info.valid_data) takeTrajectory(w, info, subs.traj, secure, now);
    });
    subs.state.take([&](const mader_msgs_AgentState& w, const dds_sample_info_t& info) {
      if (info.valid_data) takeState(w, info, subs.state, secure);
    });
    subs.stats.take([&](const mader_msgs_PlannerStats& w, const dds_sample_info_t& info) {
      if (info.valid_data) takeStats(w, info, subs.stats, secure);
    });
  }

  // The obstacles' true motion, from the scenario, at 100 Hz, up to now.
  void writeTruth(double now) {
    while (next_truth_ <= now) {
      for (const auto& o : sc_.dynamic_obstacles) {
        log_.writeObstacleTruth(
            {o.id, next_truth_, o.model.position(next_truth_), o.model.half_extent});
      }
      next_truth_ += 0.01;
    }
  }

  // Agents at their goal now: by their own state, or, for a silent (crashed) agent, because
  // its vehicle finished its last plan on the goal.
  int atGoal(double now) const {
    int at_goal = 0;
    for (size_t i = 0; i < n(); ++i) {
      if (seen_[i] && now - last_state_[i].t < 1.0) {
        if (last_state_[i].status == mader_msgs_STATUS_GOAL &&
            (last_state_[i].p - sc_.agents[i].goal).norm() <= sc_.goal_radius) {
          ++at_goal;
        }
      } else if (latest_stamp_[i] > -INFINITY && now >= latest_[i].endTime() &&
                 (latest_[i].position(latest_[i].endTime()) - sc_.agents[i].goal).norm() <=
                     sc_.goal_radius) {
        ++at_goal;
      }
    }
    return at_goal;
  }

  // The smallest safety ratio between the agents' last states so far.
  double minSeparation() {
    for (size_t i = 0; i < n(); ++i) {
      for (size_t j = i + 1; j < n(); ++j) {
        if (!seen_[i] || !seen_[j]) continue;
        const Vec3 s = sc_.agents[i].half_extent + sc_.agents[j].half_extent;
        min_sep_ = std::min(
            min_sep_,
            ((last_state_[i].p - last_state_[j].p).cwiseAbs().array() / s.array()).maxCoeff());
      }
    }
    return min_sep_;
  }

  // Every agent says it is there, by its own clock, when at_goal counts them all. With clock
  // offsets a sender's stamps run ahead of this clock: the window goes on until the last
  // committed trajectory has ended here too (at most 1 s more), so the flown paths reach the
  // goals. True when that window is over.
  bool drained(int at_goal, double now) {
    if (at_goal != static_cast<int>(n())) return false;
    if (drain_until_ < 0) {
      drain_until_ = now;
      for (size_t i = 0; i < n(); ++i)
        if (latest_stamp_[i] > -INFINITY) drain_until_ = std::max(drain_until_, latest_[i].endTime());
      drain_until_ = std::min(drain_until_, now + 1.0);
    }
    return now >= drain_until_;
  }

  long trajectories() const { return trajectories_; }
  size_t agents() const { return n(); }

  // The metrics of the window [t_start, t_end] (the flown paths take the committed
  // trajectories; *rejected_paths counts those they refuse).
  monitor::Report metrics(double t_start, double t_end, const monitor::MetricsOptions& options,
                          int* rejected_paths) {
    std::vector<monitor::FlownPath> paths;
    *rejected_paths = 0;
    for (size_t i = 0; i < n(); ++i) {
      monitor::FlownPath fp(sc_.agents[i].start);
      *rejected_paths += fp.addAll(std::move(committed_[i]));
      paths.push_back(std::move(fp));
    }
    return monitor::computeMetrics(sc_, paths, t_start, t_end, options, iterations_);
  }

  // report.json's counters of what was received, beside the metrics.
  void addCounters(json* jr, int rejected_paths) const {
    (*jr)["rejected_samples"] = rejects_.total();
    (*jr)["rejected_by_reason"] = rejects_.summary();
    (*jr)["unknown_agent_ids"] = unknown_ids_;
    (*jr)["obstacle_messages"] = obstacle_msgs_;
    (*jr)["agent_trajectories"] = trajectories_;
    (*jr)["rejected_paths"] = rejected_paths;
    json f = {{"late", 0}, {"handed", 0}, {"dropped", 0}, {"delayed", 0}, {"duplicated", 0}};
    std::string mode;
    for (const auto& [id, s] : last_stats_) {
      f["late"] = f["late"].get<long>() + s.late;
      f["handed"] = f["handed"].get<long>() + s.fault_handed;
      f["dropped"] = f["dropped"].get<long>() + s.fault_dropped;
      f["delayed"] = f["delayed"].get<long>() + s.fault_delayed;
      f["duplicated"] = f["duplicated"].get<long>() + s.fault_duplicated;
      const std::string m = s.mode ? "robust" : "mader";
      mode = mode.empty() || mode == m ? m : "mixed";
    }
    (*jr)["faults"] = f;
    (*jr)["mode"] = mode;
  }

  // The log's last line.
  monitor::EndRecord endRecord(double t_start, double t_end, monitor::EndReason reason) const {
    monitor::EndRecord end;
    end.t_start = t_start;
    end.t = t_end;
    end.reason = reason;
    end.agent_trajectories = static_cast<std::uint64_t>(trajectories_);
    end.obstacle_messages = static_cast<std::uint64_t>(obstacle_msgs_);
    end.unknown_agent_ids = static_cast<std::uint64_t>(unknown_ids_);
    for (int k = 1; k < static_cast<int>(Reject::kCount); ++k) {
      const uint64_t count = rejects_.counts[k];
      if (count > 0) end.rejected[toString(static_cast<Reject>(k))] = count;
    }
    return end;
  }

 private:
  size_t n() const { return sc_.agents.size(); }

  void takeTrajectory(const mader_msgs_Trajectory& w, const dds_sample_info_t& info,
                      dds::Reader<mader_msgs_Trajectory>& reader, bool secure, double now) {
    mader::TrajectorySample m;
    const Reject r = dds::decode(w, &m);
    if (r != Reject::kNone) {
      rejects_.add(r);
      return;
    }
    if (secure) {
      const Reject origin =
          dds::checkOrigin(reader.partitionOf(info.publication_handle), m.kind, m.id);
      if (origin != Reject::kNone) {
        // From another identity than the id's (relays for a restarted agent have a topic
        // of their own).
        rejects_.add(origin);
        return;
      }
    }
    if (m.kind != mader::TrajectoryKind::kAgent) {
      ++obstacle_msgs_;
      return;
    }
    auto it = index_of_.find(m.id);
    if (it == index_of_.end()) {
      ++unknown_ids_;
      return;
    }
    auto alive = [&](uint64_t h) { return reader.writerAlive(h); };
    if (!admitNew(m, now, info.publication_handle, alive)) return;
    ++trajectories_;
    log_.writeTrajectory(trajectoryRecordOf(m, now));
    if (m.committed) keepCommitted(it->second, std::move(m));
  }

  // A copy of the newest message taken (the same seq and stamp: republished, or a restarted
  // agent's recovered commit from its new writer before the old one's lease is out) is not a
  // new owner; anything else is admitted as new. False when it is rejected.
  template <class Alive>
  bool admitNew(const mader::TrajectorySample& m, double now, uint64_t writer, Alive&& alive) {
    auto& [top, top_stamp] = max_seq_[{m.id, m.committed}];
    if (m.seq == top && m.stamp == top_stamp) return true;
    const Reject ra = admit(m, now, writer, &binding_, alive);
    if (ra != Reject::kNone) {
      rejects_.add(ra);
      return false;
    }
    if (m.seq > top) {
      top = m.seq;
      top_stamp = m.stamp;
    }
    return true;
  }

  void keepCommitted(size_t i, mader::TrajectorySample&& m) {
    if (m.stamp > latest_stamp_[i]) {
      latest_stamp_[i] = m.stamp;
      latest_[i] = m.traj;
    }
    monitor::CommittedTrajectory ct;
    ct.seq = static_cast<std::int64_t>(m.seq);
    ct.stamp = m.stamp;
    ct.traj = std::move(m.traj);
    committed_[i].push_back(std::move(ct));
  }

  void takeState(const mader_msgs_AgentState& w, const dds_sample_info_t& info,
                 dds::Reader<mader_msgs_AgentState>& reader, bool secure) {
    StateSample s;
    if (dds::decode(w, &s) != Reject::kNone) {
      rejects_.add(Reject::kNonFinite);
      return;
    }
    monitor::StateRecord rec;
    if (!statusOf(s.status, &rec.status)) {
      rejects_.add(Reject::kBadKind);
      return;
    }
    if (secure && dds::agentOfPartition(reader.partitionOf(info.publication_handle)) != s.id) {
      rejects_.add(Reject::kForged);
      return;
    }
    auto it = index_of_.find(s.id);
    if (it == index_of_.end()) return;
    last_state_[it->second] = s;
    seen_[it->second] = true;
    rec.id = s.id;
    rec.t = s.t;
    rec.p = s.p;
    rec.v = s.v;
    rec.a = s.a;
    rec.goal = s.goal;
    log_.writeState(rec);
  }

  void takeStats(const mader_msgs_PlannerStats& w, const dds_sample_info_t& info,
                 dds::Reader<mader_msgs_PlannerStats>& reader, bool secure) {
    dds::StatsMsg s;
    if (dds::decode(w, &s) != Reject::kNone) return;
    if (secure && dds::agentOfPartition(reader.partitionOf(info.publication_handle)) != s.id) {
      rejects_.add(Reject::kForged);
      return;
    }
    const monitor::StatsRecord rec = statsRecordOf(s);
    iterations_.push_back(monitor::toIterationStats(rec, rate_));
    last_stats_[s.id] = s;
    log_.writeStats(rec);
  }

  const scenario::Scenario& sc_;
  const double rate_;
  monitor::RunLogWriter& log_;
  std::map<int, size_t> index_of_;  // agent id -> scenario index
  std::vector<std::vector<monitor::CommittedTrajectory>> committed_;
  std::vector<monitor::IterationStats> iterations_;
  std::vector<StateSample> last_state_;
  std::vector<bool> seen_;
  // Each agent's newest committed trajectory (by stamp): where a silent (crashed) agent's
  // vehicle is.
  std::vector<double> latest_stamp_;
  std::vector<PiecewisePolynomial> latest_;
  std::map<int, dds::StatsMsg> last_stats_;
  // Per (agent, committed): the newest seq taken and its stamp.
  std::map<std::pair<int, bool>, std::pair<uint64_t, double>> max_seq_;
  SenderBinding binding_;  // per agent: its cumulative counters
  RejectCounters rejects_;
  long unknown_ids_ = 0, trajectories_ = 0, obstacle_msgs_ = 0;
  double next_truth_ = 0.0, min_sep_ = INFINITY;
  double drain_until_ = -1.0;  // all at goal: the end of the window (see drained)
};

// --- the run ---------------------------------------------------------------------------------

// The run log's scenario and schedule lines, after its header (the schema is in
// docs/run-log.md).
void writeLogStart(const Setup& s, monitor::RunLogWriter* log) {
  log->writeScenario({s.sc, scenario::toYaml(s.sc)});
  // The kill and restart schedule, so that the log's readers count the collisions involving a
  // dead agent apart too (deadWindowsOf).
  for (const monitor::EventRecord& e : monitor::lifeEventRecords(s.kills, s.restarts)) {
    log->writeEvent(e);
  }
}

monitor::HeaderRecord headerOf(const Options& o) {
  monitor::HeaderRecord header;
  header.writer = "mader-monitor";
  header.rate = o.rate;
  header.timeout = o.timeout;
  header.epoch = o.epoch;
  header.domain = o.domain;
  return header;
}

// Observes until every agent is at its goal, the timeout, or a signal; why it ended.
monitor::EndReason observe(const Options& o, const sim::SimClock& clock, double t_start,
                           Subscriptions& subs, bool secure, RunState* run) {
  double next_progress = 0.0;
  while (g_running) {
    subs.ws.wait(0.005);
    const double now = clock.now();
    run->takeAll(subs, secure, now);
    run->writeTruth(now);
    const int at_goal = run->atGoal(now);
    const double min_sep = run->minSeparation();
    if (o.progress > 0 && now >= next_progress) {
      std::printf("t=%7.2f  at goal %d/%zu  min safety ratio (states) %.3f  trajectories %ld\n",
                  now, at_goal, run->agents(), min_sep, run->trajectories());
      std::fflush(stdout);
      next_progress = now + o.progress;
    }
    if (run->drained(at_goal, now)) return monitor::EndReason::kAllAtGoal;
    if (now - t_start > o.timeout) return monitor::EndReason::kTimeout;
  }
  return monitor::EndReason::kInterrupted;
}

// Writes report.json and the log's end line, prints the table; the exit code.
int finish(const Options& o, const Setup& s, double t_start, double t_end,
           monitor::EndReason end_reason, RunState& run, monitor::RunLogWriter* log) {
  int rejected_paths = 0;
  const monitor::Report rep = run.metrics(t_start, t_end, s.metrics_options, &rejected_paths);
  json jr = monitor::toJson(rep);
  jr["end_reason"] = monitor::toString(end_reason);
  jr["rate"] = o.rate;
  run.addCounters(&jr, rejected_paths);
  std::ofstream rf(o.out_dir + "/report.json");
  rf << std::setw(2) << jr << "\n";
  log->writeEnd(run.endRecord(t_start, t_end, end_reason));
  int exit_code = 1;
  if (!rep.ok()) {
    std::cerr << "mader-monitor: metrics: " << rep.error << "\n";
  } else {
    std::cout << monitor::toTable(rep);
    bool all = end_reason == monitor::EndReason::kAllAtGoal;
    for (const auto& a : rep.agents) all = all && a.reached;
    exit_code = (all && rep.collision_events == 0 && rep.workspace_violations == 0) ? 0 : 1;
  }
  std::cout << "end: " << monitor::toString(end_reason) << "  report: " << o.out_dir
            << "/report.json\n";
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  Setup s;
  CLI::App app{
      "Observes a run over DDS, checks safety independently of the agents, decides when the\n"
      "run is over, and writes DIR/run.jsonl and DIR/report.json.",
      "mader-monitor"};
  addOptions(app, &o);
  if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
  if (const int rc = prepare(app, &o, &s); rc >= 0) return rc;
  mkdir(o.out_dir.c_str(), 0755);
  mader::cli::stopOnSignals();

  std::ofstream log_file(o.out_dir + "/run.jsonl");
  if (!log_file) {
    std::cerr << "mader-monitor: cannot write " << o.out_dir << "/run.jsonl\n";
    return 2;
  }
  const sim::SimClock clock(o.epoch, o.rate);
  monitor::RunLogWriter log(log_file, headerOf(o));
  writeLogStart(s, &log);
  try {
    if (o.security.enabled()) o.security.identity = dds::kMonitorIdentity;
    dds::Participant pp(o.domain, o.security);
    Subscriptions subs(pp);
    RunState run(s.sc, o.rate, &log);
    const double t_start = 0.0;
    const monitor::EndReason end_reason = observe(o, clock, t_start, subs, pp.secure(), &run);
    const double t_end = clock.now();
    return finish(o, s, t_start, t_end, end_reason, run, &log);
  } catch (const std::exception& ex) {
    std::cerr << "mader-monitor: " << ex.what() << "\n";
    return 1;
  }
}
