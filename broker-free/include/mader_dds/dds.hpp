// A small RAII layer over Cyclone DDS's C API: participant, topics, typed writers and readers
// with explicit QoS (docs/runtime.md, Topics). Failures throw std::runtime_error with Cyclone's
// message; processes catch them in main().
#pragma once

#include <dds/dds.h>

#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "mader_msgs.h"

// Set by the build (broker-free/CMakeLists.txt) to the folder of Cyclone's security plugins.
#ifndef MADER_DDS_SECURITY_PLUGIN_DIR
#define MADER_DDS_SECURITY_PLUGIN_DIR ""
#endif

namespace mader::dds {

// Topic names.
inline constexpr const char* kTrajectoryTopic = "mader/trajectory";
inline constexpr const char* kStateTopic = "mader/state";
inline constexpr const char* kGoalTopic = "mader/goal";
inline constexpr const char* kMapTopic = "mader/static_map";
inline constexpr const char* kStatsTopic = "mader/planner_stats";
inline constexpr const char* kRecoverTopic = "mader/recover";
// The answers to a recover request: the requester's own trajectories as another agent holds
// them. A topic of their own, so that a relay is never taken for the id's owner speaking.
inline constexpr const char* kRecoverReplyTopic = "mader/recover_reply";
inline constexpr const char* kAckTopic = "mader/ack";

inline dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error(what + ": " + dds_strretcode(e));
  return e;
}

// An owned DDS entity, deleted (with its children) on destruction.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t e) : e_(e) {}
  ~Entity() {
    if (e_ > 0) dds_delete(e_);
  }
  Entity(Entity&& o) noexcept : e_(o.e_) { o.e_ = 0; }
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      if (e_ > 0) dds_delete(e_);
      e_ = o.e_;
      o.e_ = 0;
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  dds_entity_t get() const { return e_; }

 private:
  dds_entity_t e_ = 0;
};

// QoS (owned).
class Qos {
 public:
  Qos() : q_(dds_create_qos()) {}
  ~Qos() { dds_delete_qos(q_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  dds_qos_t* get() const { return q_; }

 private:
  dds_qos_t* q_;
};

// Committed trajectories and the static map: reliable, transient-local, keep last 1 per key;
// instances are not disposed when the writer goes away (a crashed agent's last trajectory
// stays a constraint for everyone).
void setDurableQos(Qos* q);
// Agent state: best effort, volatile, keep last 1.
void setStateQos(Qos* q);
// Goals and statistics: reliable, volatile, keep last `depth`.
void setReliableQos(Qos* q, int depth);

// DDS Security (docs/security.md): where the credentials of launcher/mader credentials are and
// whose this process's are. Empty `dir`: a plain participant (no security, default partition).
struct Security {
  std::string dir;       // ca.pem, governance.p7s and one folder per identity
  std::string identity;  // agent7, obstacles, monitor, goal, hostile ...
  // Where Cyclone's security plugins are (libdds_security_{auth,ac,crypto}.so).
  std::string plugin_dir = MADER_DDS_SECURITY_PLUGIN_DIR;
  bool enabled() const { return !dir.empty(); }
  // An error text when the credentials are not all there (empty: fine); not enabled is fine.
  std::string validate() const;
};
// The dds.sec.* properties of a secure participant (file: URIs into s.dir).
void setSecurityQos(const Security& s, Qos* q);

// A participant, with a publisher and a subscriber. A secure one publishes in the partition
// named after its identity (the only one its permissions grant) and subscribes to every
// partition ("*"); a plain one uses the default partition, as without a publisher.
class Participant {
 public:
  explicit Participant(uint32_t domain, const Security& security = {});
  dds_entity_t get() const { return pp_.get(); }
  dds_entity_t publisher() const { return secure_ ? pub_.get() : pp_.get(); }
  dds_entity_t subscriber() const { return secure_ ? sub_.get() : pp_.get(); }
  bool secure() const { return secure_; }
  dds_entity_t topic(const dds_topic_descriptor_t* desc, const char* name);

 private:
  Entity pp_, pub_, sub_;
  bool secure_ = false;
};

// The partition the writer of publication handle h (matched with reader r) publishes in: its
// only one, "" for the default one, or std::nullopt when the writer is unknown to r (gone) or
// has several.
std::optional<std::string> writerPartition(dds_entity_t reader, dds_instance_handle_t h);

template <typename T>
class Writer {
 public:
  Writer(Participant& pp, const dds_topic_descriptor_t* desc, const char* name, const Qos& q)
      : w_(check(dds_create_writer(pp.publisher(), pp.topic(desc, name), q.get(), nullptr),
                 "dds_create_writer")) {}
  // Returns false (and does not throw) when the write failed.
  bool write(const T& sample) { return dds_write(w_.get(), &sample) >= 0; }
  dds_entity_t get() const { return w_.get(); }

 private:
  Entity w_;
};

template <typename T>
class Reader {
 public:
  Reader(Participant& pp, const dds_topic_descriptor_t* desc, const char* name, const Qos& q)
      : r_(check(dds_create_reader(pp.subscriber(), pp.topic(desc, name), q.get(), nullptr),
                 "dds_create_reader")) {}
  // Takes up to `max` samples and calls f(sample, info) for each valid one; returns the
  // number taken (invalid-data samples, e.g. disposals, are passed with info.valid_data false).
  template <typename F>
  int take(F&& f, int max = 64) {
    std::vector<void*> samples(max, nullptr);
    std::vector<dds_sample_info_t> infos(max);
    const dds_return_t n = dds_take(r_.get(), samples.data(), infos.data(), max, max);
    if (n < 0) return 0;
    for (int i = 0; i < n; ++i) f(*static_cast<const T*>(samples[i]), infos[i]);
    dds_return_loan(r_.get(), samples.data(), n);
    return n;
  }
  dds_entity_t get() const { return r_.get(); }
  // Whether the writer with publication handle h (sample_info.publication_handle) is still
  // matched with this reader (false once it is gone or its lease expired).
  bool writerAlive(dds_instance_handle_t h) const {
    dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(r_.get(), h);
    if (e == nullptr) return false;
    dds_builtintopic_free_endpoint(e);
    return true;
  }
  // writerPartition(), remembered per writer (a writer's partition does not change here: no
  // process of the project changes its publisher's QoS).
  const std::optional<std::string>& partitionOf(dds_instance_handle_t h) {
    auto it = partitions_.find(h);
    if (it == partitions_.end() || !it->second)
      it = partitions_.insert_or_assign(h, writerPartition(r_.get(), h)).first;
    return it->second;
  }

 private:
  Entity r_;
  std::unordered_map<dds_instance_handle_t, std::optional<std::string>> partitions_;
};

// Blocks until one of the readers has data or the timeout passes.
class WaitSet {
 public:
  explicit WaitSet(Participant& pp);
  void attachReader(dds_entity_t reader);
  // Returns the number of triggered conditions (0 on timeout).
  int wait(double timeout_s);

 private:
  Entity ws_;
  std::vector<Entity> conds_;
};

}  // namespace mader::dds
