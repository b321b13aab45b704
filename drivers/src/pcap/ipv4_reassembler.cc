#include "cairn/drivers/pcap/ipv4_reassembler.h"

#include <algorithm>
#include <cstring>

namespace cairn::drivers {
namespace {
constexpr std::size_t kMaxIpPayload = 65535 - 20;
}

void Ipv4Reassembler::expire(Time now) {
  const auto old = [&](const Pending& p) { return now - p.first_seen > options_.timeout || now < p.first_seen - options_.timeout; };
  const auto before = pending_.size();
  pending_.erase(std::remove_if(pending_.begin(), pending_.end(), old), pending_.end());
  expired_ += before - pending_.size();
}

Ipv4Reassembler::Status Ipv4Reassembler::add(const Ipv4FragmentKey& key, Time capture_time, std::size_t offset_bytes,
                                             bool more_fragments, std::span<const std::byte> data) {
  expire(capture_time);
  const std::size_t end = offset_bytes + data.size();
  if (end > kMaxIpPayload || (more_fragments && data.size() % 8 != 0) || (more_fragments && data.empty())) {
    return Status::kBadFragment;
  }
  auto it = std::find_if(pending_.begin(), pending_.end(), [&](const Pending& p) { return p.key == key; });
  if (it == pending_.end()) {
    if (pending_.size() >= options_.max_pending) {
      pending_.erase(pending_.begin());
      ++expired_;
    }
    pending_.push_back(Pending{key, capture_time, {}, {}, std::nullopt});
    it = pending_.end() - 1;
  }
  Pending& p = *it;
  if (!more_fragments) {
    if ((p.total_bytes && *p.total_bytes != end) || end < p.data.size()) {
      pending_.erase(it);
      return Status::kBadFragment;
    }
    p.total_bytes = end;
  } else if (p.total_bytes && end > *p.total_bytes) {
    pending_.erase(it);
    return Status::kBadFragment;
  }
  if (p.data.size() < end) {
    p.data.resize(end);
    p.covered.resize((end + 7) / 8, false);
  }
  if (!data.empty()) std::memcpy(p.data.data() + offset_bytes, data.data(), data.size());
  for (std::size_t u = offset_bytes / 8; u < (end + 7) / 8; ++u) p.covered[u] = true;
  if (!p.total_bytes) return Status::kIncomplete;
  if (!std::all_of(p.covered.begin(), p.covered.end(), [](bool c) { return c; })) return Status::kIncomplete;
  completed_.swap(p.data);
  completed_.resize(*p.total_bytes);
  pending_.erase(it);
  return Status::kComplete;
}

}  // namespace cairn::drivers
