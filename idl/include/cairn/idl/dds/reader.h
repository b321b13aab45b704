#pragma once
// A DataReader. take_each() takes what has arrived (loaned samples: no copy, no allocation by the
// caller) and calls `f(const T&)` per valid sample; wait() sleeps until data arrives or the timeout.
// take_serialized() takes without deserialising, for tools that only count traffic.

#include <array>
#include <cstddef>
#include <cstdint>

#include <dds/dds.h>

#include "cairn/core/time.h"
#include "cairn/idl/dds/qos.h"
#include "cairn/idl/dds/topic.h"

namespace cairn::idl::dds {

class Reader {
 public:
  Reader(const Topic& topic, const QosSettings& qos);  // throws std::runtime_error
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // True when data is available (returns early), false on timeout.
  bool wait(Duration timeout);

  // Takes up to `kBatch` samples at a time until none is left; returns how many valid samples were seen.
  template <typename T, typename F>
  std::size_t take_each(F&& f) {
    std::size_t seen = 0;
    while (true) {
      std::array<void*, kBatch> samples{};
      std::array<dds_sample_info_t, kBatch> infos{};
      const int n = take_loaned(samples.data(), infos.data(), kBatch);
      if (n <= 0) return seen;
      for (int i = 0; i < n; ++i) {
        if (!infos[static_cast<std::size_t>(i)].valid_data) continue;
        f(*static_cast<const T*>(samples[static_cast<std::size_t>(i)]));
        ++seen;
      }
      return_loan(samples.data(), n);
    }
  }

  // Takes everything that has arrived, still serialised (no sample is built): how many valid samples
  // and their serialised size (CDR as Cyclone holds it, encapsulation header included).
  struct SerializedTake {
    std::size_t samples = 0;
    std::uint64_t bytes = 0;
  };
  SerializedTake take_serialized();

  std::uint32_t matched_writers() const;
  dds_entity_t handle() const { return reader_; }

 private:
  static constexpr std::size_t kBatch = 16;
  int take_loaned(void** samples, dds_sample_info_t* infos, std::size_t max);
  void return_loan(void** samples, int n);

  dds_entity_t reader_ = 0;
  dds_entity_t waitset_ = 0;
  dds_entity_t condition_ = 0;
};

}  // namespace cairn::idl::dds
