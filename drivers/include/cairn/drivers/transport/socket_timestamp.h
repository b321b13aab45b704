#pragma once
// Socket receive timestamps (SO_TIMESTAMPNS) are CLOCK_REALTIME (protocols.md §4.4); cairn's timeline
// is CLOCK_MONOTONIC. The conversion samples both clocks at the moment of conversion and keeps the
// packet's age: monotonic = now_monotonic − (now_realtime − stamp_realtime). Sampling per packet costs
// two vDSO clock reads (tens of ns) and follows NTP steps immediately instead of caching an offset.

#include <cstdint>
#include <optional>

#include "cairn/core/time.h"

struct msghdr;

namespace cairn::drivers {

// Packets older than this (or stamped in the future) mean the wall clock stepped between arrival and
// conversion; the caller then falls back to monotonic_now().
inline constexpr Duration kMaxPlausibleSocketAge = Duration::seconds(10.0);

// `stamp_realtime` is a CLOCK_REALTIME instant; returns its CLOCK_MONOTONIC equivalent, or nullopt when
// the implied age is negative (by more than 1 ms) or above kMaxPlausibleSocketAge. Thread-safe.
std::optional<Time> realtime_stamp_to_monotonic(Time stamp_realtime);

// Finds an SCM_TIMESTAMPNS control message in a received msghdr and converts it as above; nullopt
// when there is none or it is implausible. Allocation-free.
std::optional<Time> monotonic_from_timestamp_cmsg(const msghdr& message);

// Finds an SO_RXQ_OVFL control message (cumulative kernel drop count); nullopt when absent.
std::optional<std::uint32_t> drop_count_from_cmsg(const msghdr& message);

}  // namespace cairn::drivers
