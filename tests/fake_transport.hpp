// An in-memory stand-in for the DDS topics and the simulation clock, for the tests of the
// agent's parts: a bus that connects several agents' transports (every write reaches every
// endpoint, the writer's own included, as on DDS; trajectories are durable: an endpoint that
// joins later gets the last one of every key), writers that die when their endpoint leaves,
// samples injected from any writer handle, and a filter to lose messages on chosen links.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>
#include <tuple>
#include <vector>

#include "mader_agent/transport.hpp"

namespace mader::test {

class FakeBus;

class FakeTransport : public agent::Transport {
 public:
  FakeTransport(FakeBus* bus, int id, uint64_t traj_writer, uint64_t ack_writer)
      : bus_(bus), id_(id), traj_writer_(traj_writer), ack_writer_(ack_writer) {}

  void writeTrajectory(const TrajectorySample& m) override;
  void writeAck(const AckSample& m) override;
  void writeState(const StateSample& m, agent::Status status) override;
  void writeStats(const agent::IterationStats& s) override;
  void writeRecoverRequest(int id, uint64_t nonce) override;
  void writeRecoverReply(const TrajectorySample& m) override;
  void wait(double wall_s) override;
  void takeTrajectories(const OnTrajectory& f) override { drain(traj_in_, f); }
  void takeAcks(const OnAck& f) override { drain(ack_in_, f); }
  void takeGoals(const OnGoal& f) override { drain(goal_in_, f); }
  void takeRecoverRequests(const std::function<void(int)>& f) override { drain(recover_in_, f); }
  void takeRecoverReplies(const OnTrajectory& f) override { drain(reply_in_, f); }
  void takeMaps(const std::function<void(const std::vector<uint8_t>&)>& f) override {
    drain(map_in_, f);
  }
  bool trajectoryWriterAlive(uint64_t w) override;
  bool ackWriterAlive(uint64_t w) override { return trajectoryWriterAlive(w); }
  uint64_t ownTrajectoryWriter() override { return traj_writer_; }

  int id() const { return id_; }
  bool left() const;
  uint64_t trajectoryWriter() const { return traj_writer_; }
  uint64_t ackWriter() const { return ack_writer_; }
  // What this endpoint wrote (for the tests' assertions).
  std::vector<TrajectorySample> writtenTrajectories() const;
  std::vector<TrajectorySample> writtenRecoverReplies() const;
  std::vector<AckSample> writtenAcks() const;
  std::vector<agent::IterationStats> writtenStats() const;
  std::vector<std::pair<StateSample, agent::Status>> writtenStates() const;
  // Puts a sample in this endpoint's inbound queue as if it came from `writer`.
  void inject(const agent::Received<TrajectorySample>& r);
  void inject(const agent::Received<AckSample>& r);
  void inject(const agent::Received<GoalSample>& r);

 private:
  friend class FakeBus;
  template <typename Q, typename F>
  void drain(Q& q, const F& f);

  FakeBus* bus_;
  bool left_ = false;  // the endpoint left the bus (its process is gone)
  int id_;
  uint64_t traj_writer_, ack_writer_;
  std::deque<agent::Received<TrajectorySample>> traj_in_;
  std::deque<agent::Received<AckSample>> ack_in_;
  std::deque<agent::Received<GoalSample>> goal_in_;
  std::deque<int> recover_in_;
  std::deque<agent::Received<TrajectorySample>> reply_in_;
  std::vector<TrajectorySample> reply_out_;
  std::deque<std::vector<uint8_t>> map_in_;
  std::vector<TrajectorySample> traj_out_;
  std::vector<AckSample> ack_out_;
  std::vector<agent::IterationStats> stats_out_;
  std::vector<std::pair<StateSample, agent::Status>> state_out_;
};

class FakeBus {
 public:
  enum class Topic { kTrajectory, kAck, kRecover, kRecoverReply };
  // Whether a message on `topic` from endpoint id `from` reaches endpoint id `to`.
  using Filter = std::function<bool(Topic topic, int from, int to)>;

  // A new endpoint for agent `id`, with fresh writer handles; it receives the durable history.
  FakeTransport* join(int id) {
    std::lock_guard<std::mutex> lock(mu_);
    auto t = std::make_unique<FakeTransport>(this, id, next_handle_, next_handle_ + 1);
    alive_.insert(next_handle_);
    alive_.insert(next_handle_ + 1);
    next_handle_ += 2;
    for (const auto& [key, r] : durable_) t->traj_in_.push_back(r);
    endpoints_.push_back(std::move(t));
    return endpoints_.back().get();
  }
  // The endpoint's process is gone: its writers are no longer alive, nothing reaches it.
  void leave(FakeTransport* t) {
    std::lock_guard<std::mutex> lock(mu_);
    alive_.erase(t->traj_writer_);
    alive_.erase(t->ack_writer_);
    t->left_ = true;
    // Transient-local history is kept by its writer: it goes with it.
    for (auto it = durable_.begin(); it != durable_.end();)
      it = it->second.writer == t->traj_writer_ ? durable_.erase(it) : std::next(it);
    gone_.insert(t);
  }
  void setFilter(Filter f) {
    std::lock_guard<std::mutex> lock(mu_);
    filter_ = std::move(f);
  }
  // A handle of a writer that is alive but belongs to no endpoint (a forger).
  uint64_t foreignWriter() {
    std::lock_guard<std::mutex> lock(mu_);
    alive_.insert(next_handle_);
    return next_handle_++;
  }
  // Every committed trajectory an agent wrote of itself, in order (copies included).
  std::vector<TrajectorySample> committedHistory() const {
    std::lock_guard<std::mutex> lock(mu_);
    return committed_;
  }

 private:
  friend class FakeTransport;
  template <typename Push>
  void broadcast(Topic topic, const FakeTransport* from, Push push) {
    for (auto& e : endpoints_) {
      if (gone_.count(e.get()) != 0) continue;
      if (filter_ && !filter_(topic, from->id_, e->id_)) continue;
      push(*e);
    }
    cv_.notify_all();
  }

  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::unique_ptr<FakeTransport>> endpoints_;
  std::set<const FakeTransport*> gone_;
  std::set<uint64_t> alive_;
  uint64_t next_handle_ = 100;
  std::map<std::tuple<int, int, bool>, agent::Received<TrajectorySample>> durable_;
  std::vector<TrajectorySample> committed_;
  Filter filter_;
};

inline bool FakeTransport::left() const {
  std::lock_guard<std::mutex> lock(bus_->mu_);
  return left_;
}

inline void FakeTransport::writeTrajectory(const TrajectorySample& m) {
  if (left()) return;
  std::lock_guard<std::mutex> lock(bus_->mu_);
  traj_out_.push_back(m);
  agent::Received<TrajectorySample> r;
  r.msg = m;
  r.writer = traj_writer_;
  bus_->durable_[{m.id, static_cast<int>(m.kind), m.committed}] = r;
  if (m.committed && m.kind == TrajectoryKind::kAgent && m.id == id_) bus_->committed_.push_back(m);
  bus_->broadcast(FakeBus::Topic::kTrajectory, this, [&](FakeTransport& e) { e.traj_in_.push_back(r); });
}

inline void FakeTransport::writeAck(const AckSample& m) {
  if (left()) return;
  std::lock_guard<std::mutex> lock(bus_->mu_);
  ack_out_.push_back(m);
  agent::Received<AckSample> r;
  r.msg = m;
  r.writer = ack_writer_;
  bus_->broadcast(FakeBus::Topic::kAck, this, [&](FakeTransport& e) { e.ack_in_.push_back(r); });
}

inline void FakeTransport::writeState(const StateSample& m, agent::Status status) {
  if (left()) return;
  std::lock_guard<std::mutex> lock(bus_->mu_);
  state_out_.emplace_back(m, status);
}

inline void FakeTransport::writeStats(const agent::IterationStats& s) {
  if (left()) return;
  std::lock_guard<std::mutex> lock(bus_->mu_);
  stats_out_.push_back(s);
}

inline void FakeTransport::writeRecoverRequest(int id, uint64_t) {
  if (left()) return;
  std::lock_guard<std::mutex> lock(bus_->mu_);
  bus_->broadcast(FakeBus::Topic::kRecover, this, [&](FakeTransport& e) { e.recover_in_.push_back(id); });
}

inline void FakeTransport::writeRecoverReply(const TrajectorySample& m) {
  if (left()) return;
  std::lock_guard<std::mutex> lock(bus_->mu_);
  reply_out_.push_back(m);
  agent::Received<TrajectorySample> r;
  r.msg = m;
  r.writer = traj_writer_;
  bus_->broadcast(FakeBus::Topic::kRecoverReply, this, [&](FakeTransport& e) { e.reply_in_.push_back(r); });
}

inline void FakeTransport::wait(double wall_s) {
  if (left()) {
    std::this_thread::sleep_for(std::chrono::duration<double>(wall_s));
    return;
  }
  std::unique_lock<std::mutex> lock(bus_->mu_);
  bus_->cv_.wait_for(lock, std::chrono::duration<double>(wall_s), [&] {
    return !traj_in_.empty() || !ack_in_.empty() || !goal_in_.empty() || !recover_in_.empty() ||
           !reply_in_.empty() || !map_in_.empty();
  });
}

template <typename Q, typename F>
void FakeTransport::drain(Q& q, const F& f) {
  if (left()) return;
  Q taken;
  {
    std::lock_guard<std::mutex> lock(bus_->mu_);
    taken.swap(q);
  }
  for (const auto& x : taken) f(x);
}

inline bool FakeTransport::trajectoryWriterAlive(uint64_t w) {
  if (left()) return false;
  std::lock_guard<std::mutex> lock(bus_->mu_);
  return bus_->alive_.count(w) != 0;
}

inline std::vector<TrajectorySample> FakeTransport::writtenTrajectories() const {
  std::lock_guard<std::mutex> lock(bus_->mu_);
  return traj_out_;
}
inline std::vector<TrajectorySample> FakeTransport::writtenRecoverReplies() const {
  std::lock_guard<std::mutex> lock(bus_->mu_);
  return reply_out_;
}
inline std::vector<AckSample> FakeTransport::writtenAcks() const {
  std::lock_guard<std::mutex> lock(bus_->mu_);
  return ack_out_;
}
inline std::vector<agent::IterationStats> FakeTransport::writtenStats() const {
  std::lock_guard<std::mutex> lock(bus_->mu_);
  return stats_out_;
}
inline std::vector<std::pair<StateSample, agent::Status>> FakeTransport::writtenStates() const {
  std::lock_guard<std::mutex> lock(bus_->mu_);
  return state_out_;
}
inline void FakeTransport::inject(const agent::Received<TrajectorySample>& r) {
  std::lock_guard<std::mutex> lock(bus_->mu_);
  traj_in_.push_back(r);
  bus_->cv_.notify_all();
}
inline void FakeTransport::inject(const agent::Received<AckSample>& r) {
  std::lock_guard<std::mutex> lock(bus_->mu_);
  ack_in_.push_back(r);
  bus_->cv_.notify_all();
}
inline void FakeTransport::inject(const agent::Received<GoalSample>& r) {
  std::lock_guard<std::mutex> lock(bus_->mu_);
  goal_in_.push_back(r);
  bus_->cv_.notify_all();
}

// A clock whose time moves only when someone sleeps (single-threaded tests): simulation and
// wall time advance together at `rate`; CPU time moves only by addCpu (sleeping is not CPU). `on_sleep`, when set, runs after every sleep with the
// new time (the test's stand-in for the other threads: pump the inboxes, deliver messages).
class FakeClock : public agent::Clock {
 public:
  explicit FakeClock(double t0 = 0.0, double rate = 1.0) : t_(t0), rate_(rate) {}
  double now() const override { return t_; }
  void sleepFor(double sim_s) override { advance(std::max(sim_s, 1e-4)); }
  double wallNow() const override { return t_ / rate_; }
  void sleepForWall(double wall_s) override { advance(std::max(wall_s, 1e-4) * rate_); }
  double rate() const override { return rate_; }
  double cpuNow() const override { return cpu_; }
  void set(double t) { t_ = t; }
  void addCpu(double s) { cpu_ += s; }
  std::function<void(double now)> on_sleep;

 private:
  void advance(double dt) {
    t_ += dt;
    if (on_sleep) on_sleep(t_);
  }
  double t_, rate_;
  double cpu_ = 0.0;
};

}  // namespace mader::test
