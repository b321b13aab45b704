#include "cairn/drivers/radar/continental_srr520.h"

#include <cmath>
#include <limits>

#include "radar_bytes.h"

namespace cairn::drivers {

using namespace radar_detail;

namespace {

std::uint64_t fragment_bits(std::span<const std::byte, kSrr520FragmentBytes> f) {
  std::uint64_t v = 0;
  for (std::byte b : f) v = (v << 8) | static_cast<std::uint64_t>(b);
  return v;
}

std::uint32_t field(std::uint64_t bits48, const Srr520BitField& f) {
  const unsigned shift = 48 - f.first_bit - f.bits;
  return static_cast<std::uint32_t>((bits48 >> shift) & ((1ULL << f.bits) - 1));
}

// Scaled in double, stored as float (as the reference messages hold float32 fields).
float scaled(std::uint64_t bits48, std::size_t i) {
  const Srr520BitField& f = kSrr520DetectionBits[i];
  return static_cast<float>(f.scale * field(bits48, f) + f.offset);
}

}  // namespace

Srr520Detection decode_srr520_fragment(std::span<const std::byte, kSrr520FragmentBytes> fragment) {
  const std::uint64_t bits = fragment_bits(fragment);
  Srr520Detection d;
  d.range_m = scaled(bits, 0);
  d.azimuth_angle_rad = scaled(bits, 1);
  d.range_rate_m_s = scaled(bits, 2);
  d.rcs_dbsm = scaled(bits, 3);
  for (std::size_t k = 0; k < d.pdh_percent.size(); ++k) {
    d.pdh_percent[k] = static_cast<std::uint8_t>(100 * field(bits, kSrr520DetectionBits[4 + k]));
  }
  d.snr_db = scaled(bits, 9);
  return d;
}

const Srr520DetectionList* Srr520DetectionAssembler::push(std::uint32_t can_id, std::span<const std::byte> p) {
  const bool header = can_id == kSrr520NearHeaderId || can_id == kSrr520HrrHeaderId;
  const bool element = can_id == kSrr520NearElementId || can_id == kSrr520HrrElementId;
  if (!header && !element) {
    ++counters_.ignored_frames;
    return nullptr;
  }
  if (header) {
    if (p.size() < kSrr520HeaderMinBytes) {
      ++counters_.short_frames;
      return nullptr;
    }
    if (pending_) ++counters_.incomplete_lists;
    pending_ = false;
    completed_ = false;
    Srr520DetectionList& l = list_;
    l.near = can_id == kSrr520NearHeaderId;
    l.internal_time_stamp_us = read_u32be(p, 0);
    l.global_time_s = read_u32be(p, 4);
    l.global_time_ns = read_u32be(p, 8);
    l.global_time_sync_status = read_u8(p, 12);
    l.signal_status = read_u8(p, 13);
    l.sequence_counter = read_u8(p, 14);
    l.cycle_counter = read_u32be(p, 15);
    l.v_ambiguous_m_s = 0.003051851F * static_cast<float>(read_u16be(p, 19)) - 100.0F;
    l.max_range_m = 0.1F * static_cast<float>(read_u16be(p, 21));
    l.number_of_detections = read_u16be(p, 23);
    l.detections.clear();
    const std::size_t max = l.near ? kSrr520MaxNearDetections : kSrr520MaxHrrDetections;
    if (l.number_of_detections > max) {
      ++counters_.too_many_detections;
      return nullptr;
    }
    next_message_ = 0;
    if (l.number_of_detections == 0) {
      completed_ = true;
      ++counters_.lists;
      return &list_;
    }
    pending_ = true;
    return nullptr;
  }
  const bool same_scan = (can_id == kSrr520NearElementId) == list_.near;
  if (completed_ && same_scan) {
    ++counters_.unused_elements;
    return nullptr;
  }
  if (!pending_ || !same_scan) {
    ++counters_.orphan_elements;
    return nullptr;
  }
  if (p.size() < kSrr520ElementMinBytes) {
    ++counters_.short_frames;
    return nullptr;
  }
  if (p.size() >= 64 && (read_u8(p, 62) != next_message_ || read_u8(p, 63) != list_.sequence_counter)) {
    ++counters_.counter_mismatches;
    pending_ = false;
    return nullptr;
  }
  ++next_message_;
  for (std::size_t k = 0; k < kSrr520FragmentsPerElement && list_.detections.size() < list_.number_of_detections; ++k) {
    list_.detections.push_back(decode_srr520_fragment(p.subspan(k * kSrr520FragmentBytes).first<kSrr520FragmentBytes>()));
  }
  if (list_.detections.size() < list_.number_of_detections) return nullptr;
  pending_ = false;
  completed_ = true;
  ++counters_.lists;
  return &list_;
}

void continental_srr520_to_radar_detections(const Srr520DetectionList& list, Time receive_time, RadarDetections& out) {
  out.receive_time = receive_time;
  out.frame_number = list.cycle_counter;
  out.detections.clear();
  out.detections.reserve(list.detections.size());
  for (const Srr520Detection& d : list.detections) {
    RadarDetection r;
    r.position_m = Eigen::Vector3f(d.range_m * std::cos(d.azimuth_angle_rad), d.range_m * std::sin(d.azimuth_angle_rad), 0.0F);
    r.doppler_m_s = d.range_rate_m_s;
    r.snr_db = d.snr_db;
    r.noise_db = std::numeric_limits<float>::quiet_NaN();
    out.detections.push_back(r);
  }
}

}  // namespace cairn::drivers
