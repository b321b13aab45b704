#include "cairn/idl/dds/topic.h"

#include "dds_error.h"

namespace cairn::idl::dds {

Topic::Topic(const Participant& participant, const std::string& name, const dds_topic_descriptor_t& descriptor)
    : participant_(participant.handle()), name_(name) {
  topic_ = check_entity(dds_create_topic(participant_, &descriptor, name.c_str(), nullptr, nullptr),
                        "creating topic " + name);
}

Topic::~Topic() { dds_delete(topic_); }

}  // namespace cairn::idl::dds
