#include "cairn/idl/dds/reader.h"

#include <array>

#include <dds/ddsi/ddsi_serdata.h>

#include "dds_error.h"

namespace cairn::idl::dds {

Reader::Reader(const Topic& topic, const QosSettings& settings) {
  const Qos qos(settings);
  reader_ = check_entity(dds_create_reader(topic.participant(), topic.handle(), qos.get(), nullptr),
                         "creating a reader on " + topic.name());
  condition_ = check_entity(dds_create_readcondition(reader_, DDS_ANY_STATE), "creating a read condition");
  waitset_ = check_entity(dds_create_waitset(topic.participant()), "creating a waitset");
  check_entity(dds_waitset_attach(waitset_, condition_, reader_), "attaching the read condition");
}

Reader::~Reader() {
  dds_delete(waitset_);
  dds_delete(reader_);  // also deletes the read condition
}

bool Reader::wait(Duration timeout) {
  return dds_waitset_wait(waitset_, nullptr, 0, timeout.ns()) > 0;
}

int Reader::take_loaned(void** samples, dds_sample_info_t* infos, std::size_t max) {
  return dds_take(reader_, samples, infos, max, static_cast<std::uint32_t>(max));
}

void Reader::return_loan(void** samples, int n) { (void)dds_return_loan(reader_, samples, n); }

Reader::SerializedTake Reader::take_serialized() {
  SerializedTake taken;
  while (true) {
    std::array<ddsi_serdata*, kBatch> samples{};
    std::array<dds_sample_info_t, kBatch> infos{};
    const int n = dds_takecdr(reader_, samples.data(), static_cast<std::uint32_t>(kBatch), infos.data(), DDS_ANY_STATE);
    if (n <= 0) return taken;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      if (samples[i] == nullptr) continue;
      if (infos[i].valid_data) {
        ++taken.samples;
        taken.bytes += ddsi_serdata_size(samples[i]);
      }
      ddsi_serdata_unref(samples[i]);  // takecdr hands out one reference per sample
    }
  }
}

std::uint32_t Reader::matched_writers() const {
  dds_subscription_matched_status_t s{};
  if (dds_get_subscription_matched_status(reader_, &s) < 0) return 0;
  return s.current_count;
}

}  // namespace cairn::idl::dds
