#include "cairn/idl/dds/participant.h"

#include "cairn/idl/dds/qos.h"
#include "dds_error.h"

namespace cairn::idl::dds {

Participant::Participant(const ParticipantOptions& options) : domain_id_(options.domain_id) {
  if (!options.config.empty()) {
    const dds_entity_t d = dds_create_domain(options.domain_id, options.config.c_str());
    // PRECONDITION_NOT_MET: the domain exists already in this process (its config applies).
    if (d != DDS_RETCODE_PRECONDITION_NOT_MET) domain_ = check_entity(d, "creating domain with the configuration");
  }
  Qos qos;
  const std::string user_data = "enclave=" + options.enclave + ";";
  qos.set_user_data(user_data.data(), user_data.size());
  const dds_entity_t p = dds_create_participant(options.domain_id, qos.get(), nullptr);
  if (p < 0) {
    if (domain_ > 0) dds_delete(domain_);
    check_entity(p, "creating the participant");
  }
  participant_ = p;
}

Participant::~Participant() {
  dds_delete(participant_);
  if (domain_ > 0) dds_delete(domain_);
}

}  // namespace cairn::idl::dds
