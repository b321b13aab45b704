#pragma once
// IPv4 fragment reassembly (RFC 791) for offline captures: fragments are collected per
// (source, destination, identification, protocol) and the IP payload is released once the last
// fragment has been seen and every 8-byte unit up to it is covered. Overlapping fragments overwrite
// earlier bytes. At most `max_pending` datagrams are in flight (the oldest is evicted), and
// datagrams incomplete for longer than `timeout` of capture time are dropped.
// Not thread-safe.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "cairn/core/time.h"

namespace cairn::drivers {

struct Ipv4FragmentKey {
  std::array<std::uint8_t, 4> src{};
  std::array<std::uint8_t, 4> dst{};
  std::uint16_t id = 0;
  std::uint8_t protocol = 0;
  bool operator==(const Ipv4FragmentKey&) const = default;
};

struct Ipv4ReassemblerOptions {
  std::size_t max_pending = 64;
  Duration timeout = Duration::seconds(2.0);
};

class Ipv4Reassembler {
 public:
  enum class Status : std::uint8_t { kIncomplete, kComplete, kBadFragment };

  explicit Ipv4Reassembler(Ipv4ReassemblerOptions options = {}) : options_(options) {}

  // Adds one fragment: `offset_bytes` = fragment offset × 8, `more_fragments` = MF flag, `data` =
  // the fragment's IP payload. On kComplete, `completed()` holds the reassembled IP payload until
  // the next call.
  Status add(const Ipv4FragmentKey& key, Time capture_time, std::size_t offset_bytes, bool more_fragments,
             std::span<const std::byte> data);
  std::span<const std::byte> completed() const { return completed_; }

  std::uint64_t expired() const { return expired_; }  // dropped by timeout or eviction
  std::size_t pending() const { return pending_.size(); }

 private:
  struct Pending {
    Ipv4FragmentKey key;
    Time first_seen;
    std::vector<std::byte> data;
    std::vector<bool> covered;  // per 8-byte unit
    std::optional<std::size_t> total_bytes;
  };
  void expire(Time now);

  Ipv4ReassemblerOptions options_;
  std::vector<Pending> pending_;
  std::vector<std::byte> completed_;
  std::uint64_t expired_ = 0;
};

}  // namespace cairn::drivers
