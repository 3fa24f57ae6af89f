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
#include "mader_dds/clock.hpp"
#include "mader_dds/dds.hpp"
#include "mader_dds/wire.hpp"
#include "mader_monitor/flown.hpp"
#include "mader_monitor/metrics.hpp"
#include "mader_monitor/run_log.hpp"
#include "mader_scenario/scenario.hpp"

using namespace mader;
using nlohmann::json;

namespace {
std::atomic<bool> g_running{true};
void onSignal(int) { g_running = false; }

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

}  // namespace

int main(int argc, char** argv) {
  std::string path, out_dir;
  uint32_t domain = 0;
  double epoch = 0.0, rate = 1.0, timeout = -1.0, progress = 1.0;
  scenario::Scenario sc;
  CLI::App app{
      "Observes a run over DDS, checks safety independently of the agents, decides when the\n"
      "run is over, and writes DIR/run.jsonl and DIR/report.json.",
      "mader-monitor"};
  app.add_option("--scenario", path, "the scenario file (docs/scenarios.md)")
      ->type_name("S.yaml")
      ->required();
  app.add_option("--out", out_dir, "folder for run.jsonl and report.json")
      ->type_name("DIR")
      ->required();
  cli::addInteger(app, "--domain", &domain, "DDS domain");
  dds::Security security;
  app.add_option("--security", security.dir,
                 "DDS Security: folder of the credentials (launch-scripts/security.sh); the monitor "
                 "is identity 'monitor' and takes agent k's messages only from agent k's partition")
      ->type_name("DIR");
  cli::addNumber(app, "--epoch", &epoch, "simulation time 0 (unix s; 0: now)");
  cli::addNumber(app, "--rate", &rate, "simulation seconds per second");
  cli::addNumber(app, "--timeout", &timeout, "s of simulation time (<= 0: the scenario's)");
  cli::addNumber(app, "--progress", &progress, "s between progress lines (<= 0: none)");
  // The kill and restart schedule of the run (swap.sh passes its own): collisions that involve
  // an agent while it is dead are counted apart in report.json (safety.dead_agent_events).
  std::vector<std::string> kill_texts, restart_texts;
  app.add_option("--kill", kill_texts, "agent ID is killed at simulation time T (repeatable)")
      ->type_name("ID@T");
  app.add_option("--restart", restart_texts,
                 "agent ID is restarted at simulation time T (repeatable)")
      ->type_name("ID@T");
  if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
  monitor::MetricsOptions metrics_options;
  std::vector<monitor::LifeEvent> kills, restarts;
  {
    for (int pass = 0; pass < 2; ++pass) {
      for (const std::string& t : pass == 0 ? kill_texts : restart_texts) {
        monitor::LifeEvent e;
        if (const std::string err = monitor::parseLifeEvent(t, &e); !err.empty()) {
          return cli::usageError(app, (pass == 0 ? "--kill " : "--restart ") + err);
        }
        (pass == 0 ? kills : restarts).push_back(e);
      }
    }
    if (const std::string err = monitor::deadWindows(kills, restarts, &metrics_options.dead);
        !err.empty()) {
      return cli::usageError(app, "--kill/--restart: " + err);
    }
  }
  if (const std::string e = scenario::loadScenario(path, &sc); !e.empty()) {
    std::cerr << "mader-monitor: " << path << ": " << e << "\n";
    return 2;
  }
  for (const monitor::DeadWindow& w : metrics_options.dead) {
    bool known = false;
    for (const auto& a : sc.agents) known = known || a.id == w.agent_id;
    if (!known) {
      return cli::usageError(app, "--kill/--restart: no agent " + std::to_string(w.agent_id) +
                                      " in the scenario");
    }
  }
  if (timeout <= 0.0) timeout = sc.timeout;
  if (!std::isfinite(timeout) || timeout > 1e5) return cli::usageError(app, "bad --timeout");
  if (const std::string ce = dds::resolveClock(&epoch, rate); !ce.empty()) {
    return cli::usageError(app, ce);
  }
  mkdir(out_dir.c_str(), 0755);
  signal(SIGINT, onSignal);
  signal(SIGTERM, onSignal);

  std::ofstream log_file(out_dir + "/run.jsonl");
  if (!log_file) {
    std::cerr << "mader-monitor: cannot write " << out_dir << "/run.jsonl\n";
    return 2;
  }
  const dds::SimClock clock(epoch, rate);
  std::map<int, size_t> index_of;  // agent id -> scenario index
  for (size_t i = 0; i < sc.agents.size(); ++i) index_of[sc.agents[i].id] = i;
  // The schema is in docs/run-log.md.
  monitor::HeaderRecord header;
  header.writer = "mader-monitor";
  header.rate = rate;
  header.timeout = timeout;
  header.epoch = epoch;
  header.domain = domain;
  monitor::RunLogWriter log(log_file, header);
  log.writeScenario({sc, scenario::toYaml(sc)});
  // The kill and restart schedule, so that the log's readers count the collisions involving a
  // dead agent apart too (deadWindowsOf).
  for (const monitor::EventRecord& e : monitor::lifeEventRecords(kills, restarts)) log.writeEvent(e);
  int exit_code = 1;
  try {
    if (security.enabled()) security.identity = dds::kMonitorIdentity;
    dds::Participant pp(domain, security);
    const bool secure = pp.secure();
    dds::Qos durable, state_q, reliable;
    dds::setDurableQos(&durable);
    dds::setStateQos(&state_q);
    dds::setReliableQos(&reliable, 256);
    dds::Reader<mader_msgs_Trajectory> traj_r(pp, &mader_msgs_Trajectory_desc, dds::kTrajectoryTopic, durable);
    dds::Reader<mader_msgs_AgentState> state_r(pp, &mader_msgs_AgentState_desc, dds::kStateTopic, state_q);
    dds::Reader<mader_msgs_PlannerStats> stats_r(pp, &mader_msgs_PlannerStats_desc, dds::kStatsTopic, reliable);
    dds::WaitSet ws(pp);
    ws.attachReader(traj_r.get());
    ws.attachReader(state_r.get());
    ws.attachReader(stats_r.get());

    std::vector<std::vector<monitor::CommittedTrajectory>> committed(sc.agents.size());
    std::vector<monitor::IterationStats> iterations;
    std::vector<dds::StateMsg> last_state(sc.agents.size());
    std::vector<bool> seen(sc.agents.size(), false);
    // Each agent's newest committed trajectory (by stamp): where a silent (crashed) agent's
    // vehicle is.
    std::vector<double> latest_stamp(sc.agents.size(), -INFINITY);
    std::vector<PiecewisePolynomial> latest(sc.agents.size());
    std::map<int, dds::StatsMsg> last_stats;
    // Per (agent, committed): the newest seq taken and its stamp.
    std::map<std::pair<int, bool>, std::pair<uint64_t, double>> max_seq;
    dds::SenderBinding binding;  // per agent: its cumulative counters
    dds::RejectCounters rejects;
    long unknown_ids = 0, trajectories = 0, obstacle_msgs = 0;
    double next_truth = 0.0, next_progress = 0.0, min_sep = INFINITY;
    double drain_until = -1.0;  // all at goal: the end of the window (see below)
    monitor::EndReason end_reason = monitor::EndReason::kInterrupted;
    const double t_start = 0.0;
    while (g_running) {
      ws.wait(0.005);
      const double now = clock.now();
      traj_r.take([&](const mader_msgs_Trajectory& w, const dds_sample_info_t& info) {
        if (!info.valid_data) return;
        dds::TrajectoryMsg m;
        const dds::Reject r = dds::decode(w, &m);
        if (r != dds::Reject::kNone) {
          rejects.add(r);
          return;
        }
        if (secure) {
          const auto& part = traj_r.partitionOf(info.publication_handle);
          const dds::Reject origin = dds::checkOrigin(part, m.kind, m.id);
          if (origin != dds::Reject::kNone) {
            // From another identity than the id's (relays for a restarted agent have a topic
            // of their own).
            rejects.add(origin);
            return;
          }
        }
        if (m.kind != dds::Kind::kAgent) {
          ++obstacle_msgs;
          return;
        }
        auto it = index_of.find(m.id);
        if (it == index_of.end()) {
          ++unknown_ids;
          return;
        }
        // A copy of the newest message taken (the same seq and stamp: republished, or a
        // restarted agent's recovered commit from its new writer before the old one's lease is
        // out) is not a new owner; anything else is admitted as new.
        auto& [top, top_stamp] = max_seq[{m.id, m.committed}];
        const bool repeat = m.seq == top && m.stamp == top_stamp;
        if (!repeat) {
          const dds::Reject ra = dds::admit(m, now, info.publication_handle, &binding,
                                            [&](uint64_t h) { return traj_r.writerAlive(h); });
          if (ra != dds::Reject::kNone) {
            rejects.add(ra);
            return;
          }
          if (m.seq > top) {
            top = m.seq;
            top_stamp = m.stamp;
          }
        }
        ++trajectories;
        monitor::TrajectoryRecord rec;
        static_cast<mader::TrajectorySample&>(rec) = m;
        rec.recv = now;
        log.writeTrajectory(rec);
        if (m.committed) {
          if (m.stamp > latest_stamp[it->second]) {
            latest_stamp[it->second] = m.stamp;
            latest[it->second] = m.traj;
          }
          monitor::CommittedTrajectory ct;
          ct.seq = static_cast<std::int64_t>(m.seq);
          ct.stamp = m.stamp;
          ct.traj = std::move(m.traj);
          committed[it->second].push_back(std::move(ct));
        }
      });
      state_r.take([&](const mader_msgs_AgentState& w, const dds_sample_info_t& info) {
        if (!info.valid_data) return;
        dds::StateMsg s;
        if (dds::decode(w, &s) != dds::Reject::kNone) {
          rejects.add(dds::Reject::kNonFinite);
          return;
        }
        monitor::StateRecord rec;
        if (!statusOf(s.status, &rec.status)) {
          rejects.add(dds::Reject::kBadKind);
          return;
        }
        if (secure && dds::agentOfPartition(state_r.partitionOf(info.publication_handle)) != s.id) {
          rejects.add(dds::Reject::kForged);
          return;
        }
        auto it = index_of.find(s.id);
        if (it == index_of.end()) return;
        last_state[it->second] = s;
        seen[it->second] = true;
        rec.id = s.id;
        rec.t = s.t;
        rec.p = s.p;
        rec.v = s.v;
        rec.a = s.a;
        rec.goal = s.goal;
        log.writeState(rec);
      });
      stats_r.take([&](const mader_msgs_PlannerStats& w, const dds_sample_info_t& info) {
        if (!info.valid_data) return;
        dds::StatsMsg s;
        if (dds::decode(w, &s) != dds::Reject::kNone) return;
        if (secure && dds::agentOfPartition(stats_r.partitionOf(info.publication_handle)) != s.id) {
          rejects.add(dds::Reject::kForged);
          return;
        }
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
        iterations.push_back(monitor::toIterationStats(rec, rate));
        last_stats[s.id] = s;
        log.writeStats(rec);
      });
      // The obstacles' true motion, from the scenario, at 100 Hz.
      while (next_truth <= now) {
        for (const auto& o : sc.dynamic_obstacles) {
          log.writeObstacleTruth(
              {o.id, next_truth, o.model.position(next_truth), o.model.half_extent});
        }
        next_truth += 0.01;
      }
      // Progress and the end of the run.
      int at_goal = 0;
      for (size_t i = 0; i < sc.agents.size(); ++i) {
        if (seen[i] && now - last_state[i].t < 1.0) {
          if (last_state[i].status == mader_msgs_STATUS_GOAL &&
              (last_state[i].p - sc.agents[i].goal).norm() <= sc.goal_radius) {
            ++at_goal;
          }
        } else if (latest_stamp[i] > -INFINITY && now >= latest[i].endTime() &&
                   (latest[i].position(latest[i].endTime()) - sc.agents[i].goal).norm() <= sc.goal_radius) {
          ++at_goal;  // silent (crashed) agent whose vehicle finished its last plan on the goal
        }
        for (size_t j = i + 1; j < sc.agents.size(); ++j) {
          if (!seen[i] || !seen[j]) continue;
          const Vec3 s = sc.agents[i].half_extent + sc.agents[j].half_extent;
          min_sep = std::min(min_sep, ((last_state[i].p - last_state[j].p).cwiseAbs().array() / s.array()).maxCoeff());
        }
      }
      if (progress > 0 && now >= next_progress) {
        std::printf("t=%7.2f  at goal %d/%zu  min safety ratio (states) %.3f  trajectories %ld\n",
                    now, at_goal, sc.agents.size(), min_sep, trajectories);
        std::fflush(stdout);
        next_progress = now + progress;
      }
      if (at_goal == static_cast<int>(sc.agents.size())) {
        // Every agent says it is there, by its own clock. With clock offsets a sender's
        // stamps run ahead of this clock: the window goes on until the last committed
        // trajectory has ended here too (at most 1 s more), so the flown paths reach the goals.
        if (drain_until < 0) {
          drain_until = now;
          for (size_t i = 0; i < sc.agents.size(); ++i)
            if (latest_stamp[i] > -INFINITY) drain_until = std::max(drain_until, latest[i].endTime());
          drain_until = std::min(drain_until, now + 1.0);
        }
        if (now >= drain_until) {
          end_reason = monitor::EndReason::kAllAtGoal;
          break;
        }
      }
      if (now - t_start > timeout) {
        end_reason = monitor::EndReason::kTimeout;
        break;
      }
    }
    const double t_end = clock.now();
    std::vector<monitor::FlownPath> paths;
    int rejected_paths = 0;
    for (size_t i = 0; i < sc.agents.size(); ++i) {
      monitor::FlownPath fp(sc.agents[i].start);
      rejected_paths += fp.addAll(std::move(committed[i]));
      paths.push_back(std::move(fp));
    }
    const monitor::Report rep =
        monitor::computeMetrics(sc, paths, t_start, t_end, metrics_options, iterations);
    json jr = monitor::toJson(rep);
    jr["end_reason"] = monitor::toString(end_reason);
    jr["rate"] = rate;
    jr["rejected_samples"] = rejects.total();
    jr["rejected_by_reason"] = rejects.summary();
    jr["unknown_agent_ids"] = unknown_ids;
    jr["obstacle_messages"] = obstacle_msgs;
    jr["agent_trajectories"] = trajectories;
    jr["rejected_paths"] = rejected_paths;
    {
      json f = {{"late", 0}, {"handed", 0}, {"dropped", 0}, {"delayed", 0}, {"duplicated", 0}};
      std::string mode;
      for (const auto& [id, s] : last_stats) {
        f["late"] = f["late"].get<long>() + s.late;
        f["handed"] = f["handed"].get<long>() + s.fault_handed;
        f["dropped"] = f["dropped"].get<long>() + s.fault_dropped;
        f["delayed"] = f["delayed"].get<long>() + s.fault_delayed;
        f["duplicated"] = f["duplicated"].get<long>() + s.fault_duplicated;
        const std::string m = s.mode ? "robust" : "mader";
        mode = mode.empty() || mode == m ? m : "mixed";
      }
      jr["faults"] = f;
      jr["mode"] = mode;
    }
    std::ofstream rf(out_dir + "/report.json");
    rf << std::setw(2) << jr << "\n";
    {
      monitor::EndRecord end;
      end.t_start = t_start;
      end.t = t_end;
      end.reason = end_reason;
      end.agent_trajectories = static_cast<std::uint64_t>(trajectories);
      end.obstacle_messages = static_cast<std::uint64_t>(obstacle_msgs);
      end.unknown_agent_ids = static_cast<std::uint64_t>(unknown_ids);
      for (int k = 1; k < static_cast<int>(dds::Reject::kCount); ++k) {
        const uint64_t count = rejects.counts[k];
        if (count > 0) end.rejected[dds::toString(static_cast<dds::Reject>(k))] = count;
      }
      log.writeEnd(end);
    }
    if (!rep.ok()) {
      std::cerr << "mader-monitor: metrics: " << rep.error << "\n";
    } else {
      std::cout << monitor::toTable(rep);
      bool all = end_reason == monitor::EndReason::kAllAtGoal;
      for (const auto& a : rep.agents) all = all && a.reached;
      exit_code = (all && rep.collision_events == 0 && rep.workspace_violations == 0) ? 0 : 1;
    }
    std::cout << "end: " << monitor::toString(end_reason) << "  report: " << out_dir
              << "/report.json\n";
  } catch (const std::exception& ex) {
    std::cerr << "mader-monitor: " << ex.what() << "\n";
    return 1;
  }
  return exit_code;
}
