#include "mader_agent/agent_node.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "mader/statistics.hpp"
#include "mader_agent/recovery.hpp"
#include "mader_agent/vehicle_memory.hpp"
#include "mader_sim/clock.hpp"

namespace mader::agent {

SimulationClock::SimulationClock(double epoch, double rate, double offset)
    : clock_(epoch, rate, offset) {}
double SimulationClock::now() const { return clock_.now(); }
void SimulationClock::sleepFor(double sim_s) { clock_.sleepFor(sim_s); }
double SimulationClock::wallNow() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double SimulationClock::cpuNow() const {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
void SimulationClock::sleepForWall(double wall_s) {
  std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.0, wall_s)));
}

AgentNode::AgentNode(const AgentConfig& c, Transport* transport, Clock* clock, PlanFunction plan,
                     std::atomic<bool>* running)
    : c_(c),
      transport_(transport),
      clock_(clock),
      inbox_(c, transport, clock->now()),
      controller_(c, &inbox_, clock, capturing(std::move(plan)), running),
      running_(running) {}

PlanFunction AgentNode::capturing(PlanFunction plan) {
  if (c_.dump_failures.empty()) return plan;
  dumps_.emplace(c_.dump_failures, c_.dump_cap, c_.id);
  capture_ = std::make_unique<Capture>();
  Capture* cap = capture_.get();
  return [cap, plan = std::move(plan)](const PlanRequest& r) {
    PlanResult res = plan(r);
    if (!cap->have) {
      cap->have = true;
      cap->request = r;
      cap->result = res;
    }
    return res;
  };
}

void AgentNode::dumpIfFailed(const Iteration& it, std::ostream& log) {
  if (!dumps_) return;
  const bool have = capture_->have;
  capture_->have = false;
  if (it.idle || !have || !dumps_->wants(it.stats.outcome)) return;
  try {
    dumps_->write(it.stats, c_.planner, capture_->request, capture_->result);
  } catch (const std::exception& e) {
    log << "mader-agent " << c_.id << ": " << e.what() << "; no more dumps\n";
    dumps_.reset();
  }
}

void AgentNode::receiveLoop(const std::atomic<bool>& running) {
  while (running) {
    const double next_release = inbox_.nextRelease();
    const double wait_s = std::clamp((next_release - clock_->now()) / clock_->rate(), 2e-4, 0.05);
    transport_->wait(wait_s);
    inbox_.pump(clock_->now());
  }
}

void AgentNode::watchLoop(const std::atomic<bool>& running) {
  while (running) {
    clock_->sleepFor(CommitController::kWatchPeriod);
    if (const std::optional<IterationStats> e = controller_.watch()) publishStats(*e);
  }
}

void AgentNode::publishStats(const IterationStats& st) {
  transport_->writeStats(st);
  ++iterations_;
  if (committed(st.outcome)) ++commits_;
}

void AgentNode::publishLoop(const std::atomic<bool>& running) {
  const double period = 1.0 / c_.state_hz;
  while (running) {
    Status status;
    const StateSample s = inbox_.stateAt(clock_->now(), &status);
    transport_->writeState(s, status);
    clock_->sleepForWall(period);
  }
}

int AgentNode::run(std::ostream& log) {
  std::atomic<bool>* running = running_;
  if (c_.trace_acks) {
    controller_.setAckTrace([&log, id = c_.id](const std::string& s) {
      log << "mader-agent " << id << ": ack wait " << s << std::flush;
    });
  }
  std::thread receiver([&] { receiveLoop(*running); });
  if (c_.recover) {
    RecoveryTiming timing;
    timing.timeout = c_.recover_timeout;
    timing.settle = c_.recover_settle;
    std::optional<VehicleMemory> memory;
    if (!c_.vehicle_file.empty()) {
      std::string e;
      memory = readVehicleMemory(c_.vehicle_file, c_.id, &e);
      if (memory) {
        log << "mader-agent " << c_.id << ": vehicle memory: committed seq " << memory->committed.seq
            << ", last seq " << memory->last_seq << "\n";
      } else {
        log << "mader-agent " << c_.id << ": no vehicle memory (" << e << "); asking the others\n";
      }
    }
    const auto own_last =
        recover(c_.id, timing, &inbox_, transport_, clock_, *running, memory ? &*memory : nullptr);
    if (!own_last) {
      if (*running)
        log << "mader-agent " << c_.id << ": --recover: no committed trajectory of agent " << c_.id
            << " found on DDS within " << c_.recover_timeout << " s\n";
      *running = false;
      receiver.join();
      return 1;
    }
    log << "mader-agent " << c_.id << ": recovered committed trajectory seq " << own_last->seq
        << " (stamp " << own_last->stamp << "), next seq " << inbox_.lock().outbox().seq() + 1
        << "\n";
  } else {
    Inbox::Guard g = inbox_.lock();
    g.outbox().publish(g.committed(), true, g.committed().startTime(), clock_->now());
  }
  std::thread publisher([&] { publishLoop(*running); });
  // The run starts at simulation time 0 for everyone; until then the agent only holds.
  while (*running && clock_->now() < 0.0) clock_->sleepFor(std::min(0.05, -clock_->now()));
  std::thread watcher;
  if (c_.escape) watcher = std::thread([&] { watchLoop(*running); });
  while (*running) {
    const Iteration it = controller_.step();
    dumpIfFailed(it, log);
    if (!it.idle) publishStats(it.stats);
    if (it.has_escape) publishStats(it.escape);
    while (*running && clock_->now() < it.next)
      clock_->sleepFor(std::min(0.05, it.next - clock_->now()));
  }
  inbox_.setStatus(Status::kStopped);
  if (watcher.joinable()) watcher.join();
  receiver.join();
  publisher.join();
  Status status;
  StateSample s = inbox_.stateAt(clock_->now(), &status);
  s.v = s.a = Vec3::Zero();
  transport_->writeState(s, Status::kStopped);
  report(log);
  return 0;
}

void AgentNode::report(std::ostream& log) {
  Inbox::Guard g = inbox_.lock();
  const InboxCounters k = g.counters();
  const std::string rej = g.rejectSummary();
  const int id = c_.id;
  if (!rej.empty()) log << "mader-agent " << id << ": rejected samples: " << rej << "\n";
  if (k.relays_stored > 0)
    log << "mader-agent " << id << ": other agents' trajectories stored from the answers to its"
        << " recover requests: " << k.relays_stored << "\n";
  if (g.outbox().memoryErrors() > 0)
    log << "mader-agent " << id << ": vehicle memory not written " << g.outbox().memoryErrors()
        << " times; first: " << g.outbox().memoryError() << "\n";
  if (!c_.fault_in.none()) log << "mader-agent " << id << ": fault in: " << g.faultInSummary() << "\n";
  if (!c_.fault_out.none()) {
    log << "mader-agent " << id << ": fault out: " << g.outbox().shim().summary() << "\n";
  }
  if (dumps_ && dumps_->writtenTotal() > 0)
    log << "mader-agent " << id << ": dumped " << dumps_->writtenTotal() << " iterations to "
        << dumps_->dir() << " (" << dumps_->summary() << ")\n";
  if (controller_.emergencies() > 0)
    log << "mader-agent " << id << ": emergency commits " << controller_.emergencies() << "\n";
  if (controller_.watchEscapes() > 0)
    log << "mader-agent " << id << ": threat watch escapes " << controller_.watchEscapes()
        << ", committed " << controller_.watchCommits() << "\n";
  if (controller_.lateEscapes() > 0)
    log << "mader-agent " << id << ": escapes published after their start point "
        << controller_.lateEscapes() << "\n";
  if (controller_.detours() > 0)
    log << "mader-agent " << id << ": standoff detours " << controller_.detours() << "\n";
  if (controller_.guide().plans() > 0) {
    const GuidePath& gp = controller_.guide().last();
    log << "mader-agent " << id << ": guide planned " << controller_.guide().plans()
        << " times; last " << toString(gp.status) << ", " << gp.points.size() << " points, "
        << gp.length << " m, grid " << gp.cells << " cells of " << gp.spacing << " m\n";
  }
  if (c_.robust && c_.acks) {
    const std::vector<double>& w = controller_.ackWaits();
    auto ms = [&](double q) { return w.empty() ? 0.0 : 1e3 * quantile(w, q); };
    log << "mader-agent " << id << ": acknowledgements sent " << k.acks_sent << ", peers "
        << k.ack_members << ", rejected " << k.acks_rejected << ", wait for the last one median "
        << ms(0.5) << " ms, p95 " << ms(0.95) << " ms over " << w.size() << " commits\n";
  }
}

}  // namespace mader::agent
