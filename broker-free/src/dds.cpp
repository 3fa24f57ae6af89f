#include "mader_dds/dds.hpp"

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

Participant::Participant(uint32_t domain)
    : pp_(check(dds_create_participant(domain, nullptr, nullptr), "dds_create_participant")) {}

dds_entity_t Participant::topic(const dds_topic_descriptor_t* desc, const char* name) {
  // Creating the same topic twice on a participant returns the existing one's handle in
  // Cyclone 0.10 only via dds_find_topic; topics are owned by the participant either way.
  dds_entity_t t = dds_create_topic(pp_.get(), desc, name, nullptr, nullptr);
  return check(t, "dds_create_topic");
}

WaitSet::WaitSet(Participant& pp) : ws_(check(dds_create_waitset(pp.get()), "dds_create_waitset")) {}

void WaitSet::attachReader(dds_entity_t reader) {
  dds_entity_t rc = check(dds_create_readcondition(reader, DDS_ANY_STATE), "dds_create_readcondition");
  check(dds_waitset_attach(ws_.get(), rc, rc), "dds_waitset_attach");
  conds_.emplace_back(rc);
}

int WaitSet::wait(double timeout_s) {
  const dds_return_t n = dds_waitset_wait(ws_.get(), nullptr, 0, DDS_SECS(1) * timeout_s);
  return n < 0 ? 0 : static_cast<int>(n);
}

}  // namespace mader::dds
