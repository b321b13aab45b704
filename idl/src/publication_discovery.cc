#include "cairn/idl/dds/publication_discovery.h"

#include <array>
#include <cstring>
#include <thread>

#include "dds_error.h"

namespace cairn::idl::dds {

std::vector<DiscoveredPublication> discover_publications(const Participant& participant, Duration wait) {
  const dds_entity_t reader =
      check_entity(dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
                   "creating the DCPSPublication reader");
  dds_guid_t own{};
  (void)dds_get_guid(participant.handle(), &own);
  std::this_thread::sleep_for(std::chrono::nanoseconds(wait.ns()));
  std::vector<DiscoveredPublication> found;
  while (true) {
    std::array<void*, 32> samples{};
    std::array<dds_sample_info_t, 32> infos{};
    const int n = dds_take(reader, samples.data(), infos.data(), samples.size(), samples.size());
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!infos[k].valid_data || infos[k].instance_state != DDS_IST_ALIVE) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[k]);
      DiscoveredPublication p;
      p.topic_name = e->topic_name != nullptr ? e->topic_name : "";
      p.type_name = e->type_name != nullptr ? e->type_name : "";
      dds_reliability_kind_t rel{};
      dds_duration_t blocking = 0;
      if (e->qos != nullptr && dds_qget_reliability(e->qos, &rel, &blocking)) {
        p.reliability = rel == DDS_RELIABILITY_RELIABLE ? Reliability::kReliable : Reliability::kBestEffort;
      }
      dds_durability_kind_t dur{};
      if (e->qos != nullptr && dds_qget_durability(e->qos, &dur)) {
        p.durability = dur == DDS_DURABILITY_VOLATILE ? Durability::kVolatile : Durability::kTransientLocal;
      }
      p.local = std::memcmp(e->participant_key.v, own.v, sizeof(own.v)) == 0;
      found.push_back(std::move(p));
    }
    (void)dds_return_loan(reader, samples.data(), n);
    if (static_cast<std::size_t>(n) < samples.size()) break;
  }
  dds_delete(reader);
  return found;
}

}  // namespace cairn::idl::dds
