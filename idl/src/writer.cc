#include "cairn/idl/dds/writer.h"

#include "dds_error.h"

namespace cairn::idl::dds {

Writer::Writer(const Topic& topic, const QosSettings& settings) {
  const Qos qos(settings);
  writer_ = check_entity(dds_create_writer(topic.participant(), topic.handle(), qos.get(), nullptr),
                         "creating a writer on " + topic.name());
}

Writer::~Writer() { dds_delete(writer_); }

Result<void> Writer::write_raw(const void* sample) {
  const dds_return_t rc = dds_write(writer_, sample);
  if (rc < 0) return Error{dds_strretcode(rc)};
  return {};
}

Result<void> Writer::write_raw(const void* sample, Time source_timestamp_realtime) {
  const dds_return_t rc = dds_write_ts(writer_, sample, source_timestamp_realtime.ns());
  if (rc < 0) return Error{dds_strretcode(rc)};
  return {};
}

std::uint32_t Writer::matched_readers() const {
  dds_publication_matched_status_t s{};
  if (dds_get_publication_matched_status(writer_, &s) < 0) return 0;
  return s.current_count;
}

}  // namespace cairn::idl::dds
