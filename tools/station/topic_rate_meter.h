#pragma once
// What the robot offers, and at what rate: the discovered publications grouped into topics, and a meter
// that subscribes to every topic of a type cairn knows (known_message_types.h) for a while and counts
// the samples and serialised bytes that arrive. Samples are never deserialised, so metering a 10 Hz
// stream of 0.7 MB clouds costs little more than receiving it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cairn/core/time.h"
#include "cairn/idl/dds/participant.h"
#include "cairn/idl/dds/publication_discovery.h"
#include "cairn/idl/dds/qos.h"

namespace cairn::station {

// One topic name + type as other participants publish it.
struct OfferedTopic {
  std::string dds_name;   // "rt/points"
  std::string type_name;  // "sensor_msgs::msg::dds_::PointCloud2_"
  std::size_t writers = 0;
  // The weakest any writer offers (best effort if one is, volatile if one is): a reader asking for
  // this matches every writer of the topic.
  idl::dds::Reliability reliability = idl::dds::Reliability::kReliable;
  idl::dds::Durability durability = idl::dds::Durability::kTransientLocal;
};

// Remote, non-built-in publications grouped by (topic, type), sorted by topic name.
std::vector<OfferedTopic> offered_topics(const std::vector<idl::dds::DiscoveredPublication>& publications);

struct TopicTraffic {
  std::uint64_t samples = 0;
  std::uint64_t bytes = 0;  // serialised (CDR) size of those samples
  double rate_hz = 0.0;     // from the spacing of the arrivals: (samples - 1) / (last - first arrival)
  double bytes_per_s = 0.0; // rate_hz x mean sample size
};

// Subscribes to each topic whose type is known, with the topic's reliability and VOLATILE durability
// (matches any writer; a latched topic's history is not traffic of the measurement window), counts for
// `window`, and returns one entry per topic, in order: nullopt where the type is unknown or the reader
// could not be created. One sample in the window gives 1 / window Hz; none gives 0.
std::vector<std::optional<TopicTraffic>> measure_topic_traffic(const idl::dds::Participant& participant,
                                                               const std::vector<OfferedTopic>& topics,
                                                               Duration window);

}  // namespace cairn::station
