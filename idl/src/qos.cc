#include "cairn/idl/dds/qos.h"

namespace cairn::idl::dds {

QosSettings default_profile() { return QosSettings{}; }

QosSettings sensor_data_profile() {
  QosSettings q;
  q.reliability = Reliability::kBestEffort;
  q.depth = 5;
  return q;
}

QosSettings latched_profile(std::int32_t depth) {
  QosSettings q;
  q.durability = Durability::kTransientLocal;
  q.depth = depth;
  return q;
}

void Qos::Deleter::operator()(dds_qos_t* q) const { dds_delete_qos(q); }

Qos::Qos() : qos_(dds_create_qos()) {}

Qos::Qos(const QosSettings& s) : qos_(dds_create_qos()) {
  dds_qos_t* q = qos_.get();
  dds_qset_reliability(q, s.reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       s.max_blocking.ns());
  dds_qset_durability(q, s.durability == Durability::kTransientLocal ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                                     : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, s.history == History::kKeepAll ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST, s.depth);
  if (s.durability == Durability::kTransientLocal) {
    dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, s.depth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED);
  }
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
}

void Qos::set_user_data(const void* bytes, std::size_t size) { dds_qset_userdata(qos_.get(), bytes, size); }

}  // namespace cairn::idl::dds
