#include "mader_dds/dds.hpp"

#include <fstream>

namespace mader::dds {

void setDurableQos(Qos* q) {
  dds_qset_reliability(q->get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q->get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q->get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_writer_data_lifecycle(q->get(), false);
  dds_qset_destination_order(q->get(), DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
}

void setStateQos(Qos* q) {
  dds_qset_reliability(q->get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(q->get(), DDS_DURABILITY_VOLATILE);
  dds_qset_history(q->get(), DDS_HISTORY_KEEP_LAST, 1);
}

void setReliableQos(Qos* q, int depth) {
  dds_qset_reliability(q->get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q->get(), DDS_DURABILITY_VOLATILE);
  dds_qset_history(q->get(), DDS_HISTORY_KEEP_LAST, depth);
}

namespace {
std::string fileUri(const std::string& path) { return "file:" + path; }
bool readable(const std::string& path) { return std::ifstream(path).good(); }
}  // namespace

std::string Security::validate() const {
  if (!enabled()) return {};
  if (identity.empty()) return "security: no identity given";
  for (const std::string& f :
       {dir + "/ca.pem", dir + "/governance.p7s", dir + "/" + identity + "/cert.pem",
        dir + "/" + identity + "/key.pem", dir + "/" + identity + "/permissions.p7s"}) {
    if (!readable(f))
      return "security: cannot read " + f + " (launcher/mader credentials makes the credentials)";
  }
  for (const char* lib : {"auth", "ac", "crypto"}) {
    const std::string f = plugin_dir + "/libdds_security_" + lib + ".so";
    if (!readable(f)) return "security: no plugin " + f;
  }
  return {};
}

void setSecurityQos(const Security& s, Qos* q) {
  const std::string id = s.dir + "/" + s.identity;
  dds_qos_t* p = q->get();
  dds_qset_prop(p, "dds.sec.auth.library.path",
                (s.plugin_dir + "/libdds_security_auth.so").c_str());
  dds_qset_prop(p, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(p, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(p, "dds.sec.auth.identity_ca", fileUri(s.dir + "/ca.pem").c_str());
  dds_qset_prop(p, "dds.sec.auth.identity_certificate", fileUri(id + "/cert.pem").c_str());
  dds_qset_prop(p, "dds.sec.auth.private_key", fileUri(id + "/key.pem").c_str());
  dds_qset_prop(p, "dds.sec.crypto.library.path",
                (s.plugin_dir + "/libdds_security_crypto.so").c_str());
  dds_qset_prop(p, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(p, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(p, "dds.sec.access.library.path",
                (s.plugin_dir + "/libdds_security_ac.so").c_str());
  dds_qset_prop(p, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(p, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(p, "dds.sec.access.permissions_ca", fileUri(s.dir + "/ca.pem").c_str());
  dds_qset_prop(p, "dds.sec.access.governance", fileUri(s.dir + "/governance.p7s").c_str());
  dds_qset_prop(p, "dds.sec.access.permissions", fileUri(id + "/permissions.p7s").c_str());
}

namespace {
dds_entity_t createParticipant(uint32_t domain, const Security& s) {
  if (!s.enabled())
    return check(dds_create_participant(domain, nullptr, nullptr), "dds_create_participant");
  if (const std::string e = s.validate(); !e.empty()) throw std::runtime_error(e);
  Qos q;
  setSecurityQos(s, &q);
  return check(dds_create_participant(domain, q.get(), nullptr),
               "dds_create_participant (secure, identity " + s.identity + ")");
}
}  // namespace

Participant::Participant(uint32_t domain, const Security& security)
    : pp_(createParticipant(domain, security)), secure_(security.enabled()) {
  if (!secure_) return;  // writers and readers are made on the participant: the default partition
  Qos pq, sq;
  const char* mine[] = {security.identity.c_str()};
  dds_qset_partition(pq.get(), 1, mine);
  const char* all[] = {"*"};
  dds_qset_partition(sq.get(), 1, all);
  pub_ = Entity(check(dds_create_publisher(pp_.get(), pq.get(), nullptr), "dds_create_publisher"));
  sub_ =
      Entity(check(dds_create_subscriber(pp_.get(), sq.get(), nullptr), "dds_create_subscriber"));
}

std::optional<std::string> writerPartition(dds_entity_t reader, dds_instance_handle_t h) {
  dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader, h);
  if (e == nullptr) return std::nullopt;
  uint32_t n = 0;
  char** ps = nullptr;
  std::optional<std::string> out;
  if (!dds_qget_partition(e->qos, &n, &ps) || n == 0) {
    out = std::string();
  } else if (n == 1) {
    out = std::string(ps[0]);
  }
  for (uint32_t i = 0; i < n; ++i) dds_free(ps[i]);
  dds_free(ps);
  dds_builtintopic_free_endpoint(e);
  return out;
}

dds_entity_t Participant::topic(const dds_topic_descriptor_t* desc, const char* name) {
  // Creating the same topic twice on a participant returns the existing one's handle in
  // Cyclone 0.10 only via dds_find_topic; topics are owned by the participant either way.
  dds_entity_t t = dds_create_topic(pp_.get(), desc, name, nullptr, nullptr);
  return check(t, "dds_create_topic");
}

WaitSet::WaitSet(Participant& pp)
    : ws_(check(dds_create_waitset(pp.get()), "dds_create_waitset")) {}

void WaitSet::attachReader(dds_entity_t reader) {
  dds_entity_t rc =
      check(dds_create_readcondition(reader, DDS_ANY_STATE), "dds_create_readcondition");
  check(dds_waitset_attach(ws_.get(), rc, rc), "dds_waitset_attach");
  conds_.emplace_back(rc);
}

int WaitSet::wait(double timeout_s) {
  const dds_return_t n = dds_waitset_wait(ws_.get(), nullptr, 0, DDS_SECS(1) * timeout_s);
  return n < 0 ? 0 : static_cast<int>(n);
}

}  // namespace mader::dds
