#include "topic_rate_meter.h"

#include <algorithm>
#include <map>
#include <memory>
#include <thread>

#include "cairn/idl/dds/reader.h"
#include "cairn/idl/dds/topic.h"
#include "known_message_types.h"

namespace cairn::station {

namespace dds = idl::dds;

std::vector<OfferedTopic> offered_topics(const std::vector<dds::DiscoveredPublication>& publications) {
  std::map<std::pair<std::string, std::string>, OfferedTopic> by_name;
  for (const auto& p : publications) {
    if (p.local || p.topic_name.starts_with("DCPS")) continue;
    OfferedTopic& t = by_name[{p.topic_name, p.type_name}];
    t.dds_name = p.topic_name;
    t.type_name = p.type_name;
    ++t.writers;
    if (p.reliability == dds::Reliability::kBestEffort) t.reliability = dds::Reliability::kBestEffort;
    if (p.durability == dds::Durability::kVolatile) t.durability = dds::Durability::kVolatile;
  }
  std::vector<OfferedTopic> topics;
  for (auto& [key, t] : by_name) topics.push_back(std::move(t));
  return topics;
}

namespace {

struct Meter {
  std::unique_ptr<dds::Topic> topic;
  std::unique_ptr<dds::Reader> reader;
  std::size_t writers = 0;
  TopicTraffic traffic;
  Time first_arrival, last_arrival;
};

}  // namespace

std::vector<std::optional<TopicTraffic>> measure_topic_traffic(const dds::Participant& participant,
                                                               const std::vector<OfferedTopic>& topics,
                                                               Duration window) {
  std::vector<std::optional<Meter>> meters(topics.size());
  for (std::size_t i = 0; i < topics.size(); ++i) {
    const dds_topic_descriptor_t* type = known_message_type(topics[i].type_name);
    if (type == nullptr) continue;
    dds::QosSettings qos;
    qos.reliability = topics[i].reliability;
    qos.durability = dds::Durability::kVolatile;
    qos.depth = 64;  // taken every few ms: room for bursts of small samples
    try {
      Meter m;
      m.topic = std::make_unique<dds::Topic>(participant, topics[i].dds_name, *type);
      m.reader = std::make_unique<dds::Reader>(*m.topic, qos);
      m.writers = topics[i].writers;
      meters[i] = std::move(m);
    } catch (const std::runtime_error&) {
      // e.g. the same topic name offered with two types: the second one stays unmeasured.
    }
  }
  // Matching takes tens of ms; counting before it would only lower the one-sample fallback rate.
  const Time match_deadline = monotonic_now() + Duration::seconds(1.0);
  auto all_matched = [&] {
    return std::all_of(meters.begin(), meters.end(),
                       [](const auto& m) { return !m || m->reader->matched_writers() >= m->writers; });
  };
  while (!all_matched() && monotonic_now() < match_deadline) std::this_thread::sleep_for(std::chrono::milliseconds(5));

  // Polling every few ms rather than a waitset per reader: arrival times are good to ~5 ms, which is
  // what the rate needs, and one loop serves any number of topics.
  const Time end = monotonic_now() + window;
  while (monotonic_now() < end) {
    for (auto& m : meters) {
      if (!m) continue;
      const dds::Reader::SerializedTake taken = m->reader->take_serialized();
      if (taken.samples == 0) continue;
      const Time now = monotonic_now();
      if (m->traffic.samples == 0) m->first_arrival = now;
      m->last_arrival = now;
      m->traffic.samples += taken.samples;
      m->traffic.bytes += taken.bytes;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }

  std::vector<std::optional<TopicTraffic>> result(topics.size());
  for (std::size_t i = 0; i < meters.size(); ++i) {
    if (!meters[i]) continue;
    TopicTraffic t = meters[i]->traffic;
    const double span_s = (meters[i]->last_arrival - meters[i]->first_arrival).to_seconds();
    if (t.samples >= 2 && span_s > 0.0) {
      t.rate_hz = static_cast<double>(t.samples - 1) / span_s;
    } else if (t.samples > 0) {
      t.rate_hz = static_cast<double>(t.samples) / window.to_seconds();
    }
    if (t.samples > 0) t.bytes_per_s = t.rate_hz * static_cast<double>(t.bytes) / static_cast<double>(t.samples);
    result[i] = t;
  }
  return result;
}

}  // namespace cairn::station
