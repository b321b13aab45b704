#include "cairn/drivers/transport/socket_timestamp.h"

#include <sys/socket.h>

#include <cstring>
#include <ctime>

namespace cairn::drivers {

std::optional<Time> realtime_stamp_to_monotonic(Time stamp_realtime) {
  // Bracket the realtime read with two monotonic reads and use their midpoint, which halves the error
  // from being preempted between the two clock reads.
  const Time mono_before = monotonic_now();
  const Time real_now = realtime_now();
  const Time mono_after = monotonic_now();
  const Time mono_now = mono_before + (mono_after - mono_before) / 2;
  const Duration age = real_now - stamp_realtime;
  if (age < -Duration::milliseconds(1) || age > kMaxPlausibleSocketAge) return std::nullopt;
  if (age < Duration()) return mono_now;
  return mono_now - age;
}

std::optional<Time> monotonic_from_timestamp_cmsg(const msghdr& message) {
  // CMSG_FIRSTHDR/CMSG_NXTHDR take non-const pointers but do not modify the header.
  auto* header = const_cast<msghdr*>(&message);
  for (cmsghdr* c = CMSG_FIRSTHDR(header); c != nullptr; c = CMSG_NXTHDR(header, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS &&
        c->cmsg_len >= CMSG_LEN(sizeof(timespec))) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
      if (ts.tv_sec == 0 && ts.tv_nsec == 0) return std::nullopt;
      return realtime_stamp_to_monotonic(
          Time::from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec));
    }
  }
  return std::nullopt;
}

std::optional<std::uint32_t> drop_count_from_cmsg(const msghdr& message) {
  auto* header = const_cast<msghdr*>(&message);
  for (cmsghdr* c = CMSG_FIRSTHDR(header); c != nullptr; c = CMSG_NXTHDR(header, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL &&
        c->cmsg_len >= CMSG_LEN(sizeof(std::uint32_t))) {
      std::uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
      return drops;
    }
  }
  return std::nullopt;
}

}  // namespace cairn::drivers
