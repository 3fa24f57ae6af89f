#include "mader_agent/inbox.hpp"

#include <functional>
#include <string_view>

#include <octomap/OcTree.h>

#include <algorithm>

#include "mader_agent/map_boxes.hpp"

namespace mader::agent {

namespace {

// A received trajectory as the store keeps it.
StoredTrajectory stored(const TrajectorySample& m) {
  StoredTrajectory s;
  static_cast<TrajectorySample&>(s) = m;
  return s;
}

}  // namespace

Inbox::Inbox(const AgentConfig& c, Transport* transport, double t0)
    : c_(c),
      transport_(transport),
      store_(c.id),
      // One shim per topic and direction, each with a seed of its own; acknowledgements of the
      // own candidates pass through a shim of their own with the incoming spec (they are
      // inter-agent messages too).
      shim_in_(c.fault_in, sim::deriveSeed(c.fault_seed, c.id, 0)),
      shim_obst_(c.fault_obstacles, sim::deriveSeed(c.fault_seed, c.id, 1)),
      shim_ack_(c.fault_in, sim::deriveSeed(c.fault_seed, c.id, 3)),
      outbox_(c, transport),
      recovery_(c.recover),
      committed_(holdTrajectory(c.start, t0, 1.0)),
      goal_(c.goal) {
  for (int p : c.peers)
    if (p != c.id) acks_.ack(p, 0);  // known members: waited for once they are heard from
}

Inbox::~Inbox() = default;

bool Inbox::partitioned(int from, double now) const {
  for (const sim::Partition& p : c_.partitions)
    if (p.cuts(from, c_.id, now)) return true;
  return false;
}

// Acknowledges candidate `seq` of agent `to` (held in the store), with the seq of the own last
// committed trajectory. Under the lock.
void Inbox::sendAck(int to, uint64_t seq) {
  AckSample m;
  m.from = c_.id;
  m.to = to;
  m.seq = seq;
  m.committed_seq = outbox_.lastCommittedSeq();
  transport_->writeAck(m);
  ++acks_sent_;
}

void Inbox::onTrajectory(const Received<TrajectorySample>& r, double now) {
  std::lock_guard<std::mutex> lock(mu_);
  if (r.reject != Reject::kNone) {
    rejects_.add(r.reject);
    return;
  }
  const TrajectorySample& m = r.msg;
  const bool agent = m.kind == TrajectoryKind::kAgent;
  if (agent && m.id == c_.id) {
    // Our own, echoed back. A newer one than we sent, from another writer, speaks for us: forged
    // (while recovering nothing has been sent yet; the relays come on their own topic).
    if (!recovery_.active() && r.writer != transport_->ownTrajectoryWriter() && m.seq > outbox_.seq())
      rejects_.add(Reject::kForged);
    return;
  }
  const TrajectoryKind kind = m.kind;
  // Already held (a relay for a restarted agent, or a duplicate): nothing new. A copy of a held
  // candidate is acknowledged again (the first acknowledgement may be lost).
  const StoredTrajectory* held = store_.find(kind, m.id, m.committed);
  if (held != nullptr && held->seq >= m.seq) {
    if (agent && !m.committed && held->seq == m.seq && !partitioned(m.id, now)) sendAck(m.id, m.seq);
    return;
  }
  const Reject ra = admit(m, now, r.writer, &binding_, [&](uint64_t h) {
    return transport_->trajectoryWriterAlive(h);
  });
  if (ra != Reject::kNone) {
    rejects_.add(ra);
    return;
  }
  if (agent && partitioned(m.id, now)) {
    ++cut_;
    return;
  }
  StoredTrajectory s = stored(m);
  sim::FaultShim& shim = agent ? shim_in_ : shim_obst_;
  if (shim.spec().none()) {
    in_queue_.push(now, std::move(s));
  } else {
    for (double t : shim.schedule(now)) in_queue_.push(t, s);
  }
}

void Inbox::release(double now) {
  std::lock_guard<std::mutex> lock(mu_);
  in_queue_.popReady(now, [&](StoredTrajectory s) {
    s.recv = now;
    // Late: delivered more than delta_DC after its stamp (the run's messages only, not the
    // holds agents publish while they start up), counted once per message new to the store.
    const bool agent = s.kind == TrajectoryKind::kAgent;
    const bool is_late = agent && s.stamp >= 0.0 && now - s.stamp > c_.delta_dc;
    const int id = s.id;
    const uint64_t sq = s.seq;
    const bool candidate = agent && !s.committed;
    if (store_.insert(std::move(s)) == TrajectoryStore::Insert::kStored && is_late) ++late_;
    if (candidate) {
      const StoredTrajectory* held = store_.find(TrajectoryKind::kAgent, id, false);
      if (held != nullptr && held->seq == sq) sendAck(id, sq);
    }
  });
  ack_queue_.popReady(now, [&](const AckSample& m) { acks_.ack(m.from, m.seq, m.committed_seq); });
  outbox_.release(now);
}

void Inbox::onAck(const Received<AckSample>& r, double now) {
  std::lock_guard<std::mutex> lock(mu_);
  if (r.reject != Reject::kNone) {
    rejects_.add(r.reject);
    ++acks_rejected_;
    return;
  }
  const AckSample& m = r.msg;
  if (m.to != c_.id) {
    // Between two others: its sender runs the protocol, so it is a peer to wait for (an agent
    // that restarts learns whom to wait for before its first commit). Not a binding: a
    // forger's acknowledgement to another agent cannot be told from a real one here, and would
    // at worst make this agent wait for a real agent.
    if (m.from != c_.id) acks_.ack(m.from, 0);
    return;
  }
  // Of a seq this agent has not published yet, or from a second live writer for the id: forged.
  if (m.seq > outbox_.seq() ||
      !ack_binding_.accept(TrajectoryKind::kAgent, m.from, r.writer,
                           [&](uint64_t h) { return transport_->ackWriterAlive(h); })) {
    rejects_.add(Reject::kForged);
    ++acks_rejected_;
    return;
  }
  if (partitioned(m.from, now)) {
    ++cut_;
    return;
  }
  if (shim_ack_.spec().none()) {
    ack_queue_.push(now, m);
  } else {
    for (double t : shim_ack_.schedule(now)) ack_queue_.push(t, m);
  }
}

void Inbox::onRecoverRequest(int id) {
  std::lock_guard<std::mutex> lock(mu_);
  if (id < 0 || id >= kMaxId || id == c_.id) return;
  // The committed trajectory held of the agent (where its vehicle is), and its candidate when
  // one is held (so that it resumes its seqs above it), on the reply topic: on the trajectory
  // topic a relay would claim the id for this agent's writer at a receiver that lacks it.
  // Then every other agent's trajectory held: nobody republishes for an agent that is down,
  // and the restarted one would know nothing of where that one's vehicle rests.
  for (bool committed : {true, false}) {
    const StoredTrajectory* s = store_.find(TrajectoryKind::kAgent, id, committed);
    if (s != nullptr) transport_->writeRecoverReply(TrajectorySample(*s));
  }
  for (const StoredTrajectory& s : store_.ofKind(TrajectoryKind::kAgent))
    if (s.id != id) transport_->writeRecoverReply(TrajectorySample(s));
}

void Inbox::onRecoverReply(const Received<TrajectorySample>& r, double now) {
  std::lock_guard<std::mutex> lock(mu_);
  // Only the restarted agent listens: to its own trajectories while it recovers, to the others'
  // until it has settled (Recovery::relaysOpen).
  if (!recovery_.relaysOpen() || r.msg.kind != TrajectoryKind::kAgent) return;
  const bool own = r.msg.id == c_.id;
  if (own && !recovery_.active()) return;
  if (r.reject != Reject::kNone) {
    rejects_.add(r.reject);
    return;
  }
  if (own) {
    recovery_.offer(r.msg);
    return;
  }
  // Another agent's, as a constraint beside what that agent publishes itself: no writer
  // binding (the relaying agent does not own the id), no acknowledgement.
  const Reject rt = checkTiming(r.msg, now);
  if (rt != Reject::kNone) {
    rejects_.add(rt);
    return;
  }
  StoredTrajectory s = stored(r.msg);
  s.recv = now;
  if (store_.insertRelayed(std::move(s)) == TrajectoryStore::Insert::kStored) ++relays_stored_;
}

void Inbox::onGoal(const Received<GoalSample>& r) {
  if (r.reject != Reject::kNone || r.msg.id != c_.id) return;
  std::lock_guard<std::mutex> lock(mu_);
  goal_ = r.msg.goal;
  status_ = Status::kFlying;
}

void Inbox::onMap(const std::vector<uint8_t>& bytes) {
  const size_t hash = std::hash<std::string_view>{}(
      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (map_ && hash == map_hash_) return;  // the same map again (it is republished)
  }
  std::unique_ptr<octomap::OcTree> tree;
  const std::string e = node::readOctree(bytes, &tree);
  std::lock_guard<std::mutex> lock(mu_);
  if (!e.empty()) {
    rejects_.add(Reject::kBadSizes);
    return;
  }
  map_ = std::move(tree);
  map_hash_ = hash;
  ++map_version_;
}

void Inbox::pump(double now) {
  transport_->takeTrajectories([&](const Received<TrajectorySample>& r) { onTrajectory(r, now); });
  release(now);
  transport_->takeAcks([&](const Received<AckSample>& r) { onAck(r, now); });
  transport_->takeRecoverRequests([&](int id) { onRecoverRequest(id); });
  transport_->takeRecoverReplies(
      [&](const Received<TrajectorySample>& r) { onRecoverReply(r, now); });
  transport_->takeGoals([&](const Received<GoalSample>& r) { onGoal(r); });
  transport_->takeMaps([&](const std::vector<uint8_t>& b) { onMap(b); });
}

double Inbox::nextRelease() const {
  std::lock_guard<std::mutex> lock(mu_);
  return std::min({in_queue_.nextRelease(), ack_queue_.nextRelease(), outbox_.nextRelease()});
}

StateSample Inbox::stateAt(double t, Status* status) const {
  std::lock_guard<std::mutex> lock(mu_);
  StateSample s;
  s.id = c_.id;
  s.t = t;
  s.p = committed_.position(t);
  s.v = committed_.velocity(t);
  s.a = committed_.acceleration(t);
  s.goal = goal_;
  *status = status_;
  return s;
}

void Inbox::setStatus(Status s) {
  std::lock_guard<std::mutex> lock(mu_);
  status_ = s;
}

// A peer whose acknowledgement a commit waits for: an agent this one plans around whose
// acknowledgement writer (or, before it has acknowledged anything to this agent, its trajectory
// writer) is alive; a crashed one is waited for until its lease expires.
bool Inbox::ackAlive(int peer) const {
  if (store_.find(TrajectoryKind::kAgent, peer, true) == nullptr) return false;
  const uint64_t h = ack_binding_.owner(TrajectoryKind::kAgent, peer);
  if (h != 0) return transport_->ackWriterAlive(h);
  const uint64_t t = binding_.owner(TrajectoryKind::kAgent, peer);
  return t != 0 && transport_->trajectoryWriterAlive(t);
}

// An acknowledgement counts once the acknowledger's committed trajectory it names is in the
// store (AckTracker).
bool Inbox::holdsCommitted(int peer, uint64_t committed_seq) const {
  const StoredTrajectory* s = store_.find(TrajectoryKind::kAgent, peer, true);
  return committed_seq == 0 || (s != nullptr && s->seq >= committed_seq);
}

std::vector<Box> Inbox::Guard::boxesNear(const Vec3& p, double reach, size_t max_boxes) const {
  if (!in_->map_) return {};
  return node::boxesNear(*in_->map_, p, reach, max_boxes);
}

bool Inbox::Guard::acknowledged(uint64_t seq) const {
  return in_->acks_.complete(
      seq, [&](int p) { return in_->ackAlive(p); },
      [&](int p, uint64_t cs) { return in_->holdsCommitted(p, cs); });
}

std::vector<int> Inbox::Guard::missingAcknowledgements(uint64_t seq) const {
  return in_->acks_.missing(
      seq, [&](int p) { return in_->ackAlive(p); },
      [&](int p, uint64_t cs) { return in_->holdsCommitted(p, cs); });
}

std::string Inbox::Guard::ackWaitReport(uint64_t seq) const {
  const Inbox& in = *in_;
  std::string out;
  for (int p : missingAcknowledgements(seq)) {
    const AckTracker::Acked* a = in.acks_.find(p);
    const StoredTrajectory* c = in.store_.find(TrajectoryKind::kAgent, p, true);
    const StoredTrajectory* k = in.store_.find(TrajectoryKind::kAgent, p, false);
    const uint64_t aw = in.ack_binding_.owner(TrajectoryKind::kAgent, p);
    const uint64_t tw = in.binding_.owner(TrajectoryKind::kAgent, p);
    auto alive = [](uint64_t h, bool a) { return h == 0 ? "none" : a ? "alive" : "gone"; };
    out += "  peer " + std::to_string(p) + ": acked seq " + std::to_string(a ? a->seq : 0) +
           " naming committed " + std::to_string(a ? a->committed_seq : 0) +
           "; holds its committed " + (c ? std::to_string(c->seq) : std::string("none")) +
           ", candidate " + (k ? std::to_string(k->seq) : std::string("none")) +
           "; ack writer " + alive(aw, aw != 0 && in.transport_->ackWriterAlive(aw)) +
           ", trajectory writer " + alive(tw, tw != 0 && in.transport_->trajectoryWriterAlive(tw)) +
           "\n";
  }
  return out;
}

InboxCounters Inbox::Guard::counters() const {
  const Inbox& in = *in_;
  InboxCounters k;
  k.rejected = in.rejects_.total();
  k.late = in.late_;
  k.cut = in.cut_;
  k.acks_sent = in.acks_sent_;
  k.acks_rejected = in.acks_rejected_;
  k.ack_members = in.acks_.members();
  k.relays_stored = in.relays_stored_;
  const sim::FaultShim* shims[] = {&in.shim_in_, &in.outbox_.shim(), &in.shim_obst_, &in.shim_ack_};
  for (const sim::FaultShim* f : shims) {
    const sim::FaultCounters& fc = f->counters();
    const sim::FaultSpec& sp = f->spec();
    k.fault_handed += fc.handed;
    k.fault_dropped += fc.dropped;
    k.fault_duplicated += fc.duplicated;
    const bool delays = sp.delay_s > 0 || sp.jitter.kind != sim::JitterKind::kNone || sp.reorder > 0;
    if (delays) k.fault_delayed += fc.delivered;
  }
  k.fault_dropped += in.cut_;
  return k;
}

void Inbox::Guard::resume(const TrajectorySample& own_last, uint64_t seen_seq) {
  in_->committed_ = own_last.traj;
  in_->outbox_.resume(own_last, seen_seq);
}

}  // namespace mader::agent
