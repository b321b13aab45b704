#include "cairn/drivers/radar/ti_mmwave_frame.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "radar_bytes.h"

namespace cairn::drivers {

using namespace radar_detail;

namespace {

// Header field offsets, protocols.md §5.2.
constexpr std::size_t kOffVersion = 8;
constexpr std::size_t kOffTotalLength = 12;
constexpr std::size_t kOffPlatform = 16;
constexpr std::size_t kOffFrameNumber = 20;
constexpr std::size_t kOffTimeCpuCycles = 24;
constexpr std::size_t kOffNumDetected = 28;
constexpr std::size_t kOffNumTlvs = 32;
constexpr std::size_t kOffSubframe = 36;

constexpr std::size_t kStatsBytes = 24;
constexpr std::size_t kTemperatureBytes = 28;
constexpr float kTenthDb = 0.1F;

void read_profile(std::span<const std::byte> payload, std::vector<std::uint16_t>& out) {
  out.resize(payload.size() / 2);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = read_u16le(payload, 2 * i);
}

}  // namespace

void TiMmwaveFrame::clear() {
  header = {};
  detections.detections.clear();
  detections.frame_number = 0;
  detections.receive_time = Time();
  has_side_info = false;
  range_profile.clear();
  noise_profile.clear();
  stats.reset();
  temperature.reset();
  azimuth_static_heat_map_bytes = 0;
  range_doppler_heat_map_bytes = 0;
  azimuth_elevation_heat_map_bytes = 0;
  unknown_tlvs = 0;
}

const char* to_string(TiMmwaveFrameStatus status) {
  switch (status) {
    case TiMmwaveFrameStatus::kOk: return "ok";
    case TiMmwaveFrameStatus::kBadMagic: return "bad magic word";
    case TiMmwaveFrameStatus::kShortHeader: return "short header";
    case TiMmwaveFrameStatus::kBadTotalLength: return "bad totalPacketLen";
    case TiMmwaveFrameStatus::kTooManyTlvs: return "too many TLVs";
    case TiMmwaveFrameStatus::kTooManyDetections: return "too many detections";
    case TiMmwaveFrameStatus::kTlvOverrun: return "TLV runs past the frame";
    case TiMmwaveFrameStatus::kBadTlvLength: return "bad TLV length";
    case TiMmwaveFrameStatus::kDuplicateTlv: return "duplicate TLV";
    case TiMmwaveFrameStatus::kNonFinitePoint: return "non-finite point";
    case TiMmwaveFrameStatus::kSideInfoWithoutPoints: return "side info without points";
  }
  return "unknown";
}

TiMmwaveFrameStatus decode_ti_mmwave_header(std::span<const std::byte> bytes, TiMmwaveFrameHeader& h) {
  if (bytes.size() < kTiMmwaveHeaderBytes) return TiMmwaveFrameStatus::kShortHeader;
  if (!std::equal(kTiMmwaveMagicWord.begin(), kTiMmwaveMagicWord.end(), bytes.begin())) {
    return TiMmwaveFrameStatus::kBadMagic;
  }
  h.version = read_u32le(bytes, kOffVersion);
  h.total_packet_length_bytes = read_u32le(bytes, kOffTotalLength);
  h.platform = read_u32le(bytes, kOffPlatform);
  h.frame_number = read_u32le(bytes, kOffFrameNumber);
  h.time_cpu_cycles = read_u32le(bytes, kOffTimeCpuCycles);
  h.num_detected_objects = read_u32le(bytes, kOffNumDetected);
  h.num_tlvs = read_u32le(bytes, kOffNumTlvs);
  h.subframe_number = read_u32le(bytes, kOffSubframe);
  return TiMmwaveFrameStatus::kOk;
}

TiMmwaveFrameStatus decode_ti_mmwave_frame(std::span<const std::byte> bytes, Time receive_time, TiMmwaveFrame& out,
                                           const TiMmwaveDecoderOptions& options) {
  out.clear();
  TiMmwaveFrameHeader& h = out.header;
  if (const auto s = decode_ti_mmwave_header(bytes, h); s != TiMmwaveFrameStatus::kOk) return s;
  if (h.total_packet_length_bytes < kTiMmwaveHeaderBytes || h.total_packet_length_bytes > options.max_frame_bytes ||
      h.total_packet_length_bytes > bytes.size()) {
    return TiMmwaveFrameStatus::kBadTotalLength;
  }
  if (h.num_tlvs > options.max_tlvs) return TiMmwaveFrameStatus::kTooManyTlvs;
  if (h.num_detected_objects > options.max_detections) return TiMmwaveFrameStatus::kTooManyDetections;

  const std::span<const std::byte> frame = bytes.first(h.total_packet_length_bytes);
  out.detections.receive_time = receive_time;
  out.detections.frame_number = h.frame_number;
  const std::size_t n = h.num_detected_objects;
  bool have_points = false;
  std::span<const std::byte> side_info;
  std::uint32_t seen_types = 0;  // bit t set once known type t was decoded

  std::size_t off = kTiMmwaveHeaderBytes;
  for (std::uint32_t t = 0; t < h.num_tlvs; ++t) {
    if (frame.size() - off < kTiMmwaveTlvHeaderBytes) return TiMmwaveFrameStatus::kTlvOverrun;
    const std::uint32_t type = read_u32le(frame, off);
    const std::uint32_t length = read_u32le(frame, off + 4);
    off += kTiMmwaveTlvHeaderBytes;
    if (length > frame.size() - off) return TiMmwaveFrameStatus::kTlvOverrun;
    const std::span<const std::byte> payload = frame.subspan(off, length);
    off += length;

    if (type >= 1 && type <= 9) {
      const std::uint32_t bit = 1U << type;
      if ((seen_types & bit) != 0) return TiMmwaveFrameStatus::kDuplicateTlv;
      seen_types |= bit;
    }
    switch (static_cast<TiMmwaveTlvType>(type)) {
      case TiMmwaveTlvType::kDetectedPoints: {
        if (length != n * kTiMmwaveBytesPerPoint) return TiMmwaveFrameStatus::kBadTlvLength;
        out.detections.detections.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          RadarDetection& d = out.detections.detections[i];
          const std::size_t p = i * kTiMmwaveBytesPerPoint;
          d.position_m = Eigen::Vector3f(read_f32le(payload, p), read_f32le(payload, p + 4), read_f32le(payload, p + 8));
          d.doppler_m_s = read_f32le(payload, p + 12);
          if (!d.position_m.allFinite() || !std::isfinite(d.doppler_m_s)) return TiMmwaveFrameStatus::kNonFinitePoint;
          d.snr_db = std::numeric_limits<float>::quiet_NaN();
          d.noise_db = std::numeric_limits<float>::quiet_NaN();
        }
        have_points = true;
        break;
      }
      case TiMmwaveTlvType::kDetectedPointsSideInfo:
        if (length != n * kTiMmwaveBytesPerSideInfo) return TiMmwaveFrameStatus::kBadTlvLength;
        side_info = payload;  // applied after all TLVs: the order of TLV 1 and 7 is not fixed by §5.2
        break;
      case TiMmwaveTlvType::kRangeProfile:
      case TiMmwaveTlvType::kNoiseProfile:
        if (length % 2 != 0) return TiMmwaveFrameStatus::kBadTlvLength;
        if (options.keep_profiles) {
          read_profile(payload, type == 2 ? out.range_profile : out.noise_profile);
        }
        break;
      case TiMmwaveTlvType::kStats: {
        if (length != kStatsBytes) return TiMmwaveFrameStatus::kBadTlvLength;
        TiMmwaveStats s;
        s.inter_frame_processing_time_us = read_u32le(payload, 0);
        s.transmit_output_time_us = read_u32le(payload, 4);
        s.inter_frame_processing_margin_us = read_u32le(payload, 8);
        s.inter_chirp_processing_margin_us = read_u32le(payload, 12);
        s.active_frame_cpu_load_percent = read_u32le(payload, 16);
        s.inter_frame_cpu_load_percent = read_u32le(payload, 20);
        out.stats = s;
        break;
      }
      case TiMmwaveTlvType::kTemperatureStats: {
        if (length != kTemperatureBytes) return TiMmwaveFrameStatus::kBadTlvLength;
        TiMmwaveTemperatureStats s;
        s.temp_report_valid = read_i32le(payload, 0);
        s.time_ms = read_u32le(payload, 4);
        for (std::size_t i = 0; i < s.temperatures_c.size(); ++i) s.temperatures_c[i] = read_i16le(payload, 8 + 2 * i);
        out.temperature = s;
        break;
      }
      case TiMmwaveTlvType::kAzimuthStaticHeatMap:
        if (length % 4 != 0) return TiMmwaveFrameStatus::kBadTlvLength;  // complex i16 pairs
        out.azimuth_static_heat_map_bytes = length;
        break;
      case TiMmwaveTlvType::kRangeDopplerHeatMap:
        if (length % 2 != 0) return TiMmwaveFrameStatus::kBadTlvLength;
        out.range_doppler_heat_map_bytes = length;
        break;
      case TiMmwaveTlvType::kAzimuthElevationStaticHeatMap:
        if (length % 4 != 0) return TiMmwaveFrameStatus::kBadTlvLength;
        out.azimuth_elevation_heat_map_bytes = length;
        break;
      default:
        ++out.unknown_tlvs;
        break;
    }
  }
  if (!side_info.empty() || (n == 0 && (seen_types & (1U << 7)) != 0)) {
    if (!have_points) return TiMmwaveFrameStatus::kSideInfoWithoutPoints;
    for (std::size_t i = 0; i < n; ++i) {
      RadarDetection& d = out.detections.detections[i];
      d.snr_db = static_cast<float>(read_i16le(side_info, 4 * i)) * kTenthDb;
      d.noise_db = static_cast<float>(read_i16le(side_info, 4 * i + 2)) * kTenthDb;
    }
    out.has_side_info = true;
  }
  return TiMmwaveFrameStatus::kOk;
}

}  // namespace cairn::drivers
