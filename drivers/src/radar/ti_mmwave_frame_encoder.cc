#include "cairn/drivers/radar/ti_mmwave_frame_encoder.h"

#include <cmath>

#include "radar_bytes.h"

namespace cairn::drivers {

using namespace radar_detail;

namespace {

std::int16_t tenth_db(float db) { return static_cast<std::int16_t>(std::lround(db * 10.0F)); }

void put_tlv_header(std::vector<std::byte>& out, std::uint32_t type, std::size_t length) {
  const std::size_t off = out.size();
  out.resize(off + kTiMmwaveTlvHeaderBytes);
  write_u32le(out, off, type);
  write_u32le(out, off + 4, static_cast<std::uint32_t>(length));
}

void put_u16s(std::vector<std::byte>& out, std::uint32_t type, const std::vector<std::uint16_t>& v) {
  put_tlv_header(out, type, 2 * v.size());
  const std::size_t off = out.size();
  out.resize(off + 2 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i) write_u16le(out, off + 2 * i, v[i]);
}

}  // namespace

void encode_ti_mmwave_frame(const TiMmwaveFrameContent& c, std::vector<std::byte>& out) {
  const std::size_t begin = out.size();
  out.resize(begin + kTiMmwaveHeaderBytes);
  const std::size_t n = c.detections.size();
  std::uint32_t num_tlvs = 0;

  if (c.points && n > 0) {
    put_tlv_header(out, static_cast<std::uint32_t>(TiMmwaveTlvType::kDetectedPoints), n * kTiMmwaveBytesPerPoint);
    const std::size_t off = out.size();
    out.resize(off + n * kTiMmwaveBytesPerPoint);
    for (std::size_t i = 0; i < n; ++i) {
      const RadarDetection& d = c.detections[i];
      const std::size_t p = off + i * kTiMmwaveBytesPerPoint;
      write_f32le(out, p, d.position_m.x());
      write_f32le(out, p + 4, d.position_m.y());
      write_f32le(out, p + 8, d.position_m.z());
      write_f32le(out, p + 12, d.doppler_m_s);
    }
    ++num_tlvs;
  }
  if (!c.range_profile.empty()) {
    put_u16s(out, static_cast<std::uint32_t>(TiMmwaveTlvType::kRangeProfile), c.range_profile);
    ++num_tlvs;
  }
  if (!c.noise_profile.empty()) {
    put_u16s(out, static_cast<std::uint32_t>(TiMmwaveTlvType::kNoiseProfile), c.noise_profile);
    ++num_tlvs;
  }
  for (const TiMmwaveRawTlv& t : c.extra_tlvs) {
    put_tlv_header(out, t.type, t.payload.size());
    out.insert(out.end(), t.payload.begin(), t.payload.end());
    ++num_tlvs;
  }
  if (c.stats) {
    put_tlv_header(out, static_cast<std::uint32_t>(TiMmwaveTlvType::kStats), 24);
    const std::size_t off = out.size();
    out.resize(off + 24);
    const TiMmwaveStats& s = *c.stats;
    const std::uint32_t v[6] = {s.inter_frame_processing_time_us, s.transmit_output_time_us,
                                s.inter_frame_processing_margin_us, s.inter_chirp_processing_margin_us,
                                s.active_frame_cpu_load_percent, s.inter_frame_cpu_load_percent};
    for (std::size_t i = 0; i < 6; ++i) write_u32le(out, off + 4 * i, v[i]);
    ++num_tlvs;
  }
  if (c.side_info && n > 0) {
    put_tlv_header(out, static_cast<std::uint32_t>(TiMmwaveTlvType::kDetectedPointsSideInfo), n * kTiMmwaveBytesPerSideInfo);
    const std::size_t off = out.size();
    out.resize(off + n * kTiMmwaveBytesPerSideInfo);
    for (std::size_t i = 0; i < n; ++i) {
      write_u16le(out, off + 4 * i, static_cast<std::uint16_t>(tenth_db(c.detections[i].snr_db)));
      write_u16le(out, off + 4 * i + 2, static_cast<std::uint16_t>(tenth_db(c.detections[i].noise_db)));
    }
    ++num_tlvs;
  }
  if (c.temperature) {
    put_tlv_header(out, static_cast<std::uint32_t>(TiMmwaveTlvType::kTemperatureStats), 28);
    const std::size_t off = out.size();
    out.resize(off + 28);
    write_u32le(out, off, static_cast<std::uint32_t>(c.temperature->temp_report_valid));
    write_u32le(out, off + 4, c.temperature->time_ms);
    for (std::size_t i = 0; i < 10; ++i) {
      write_u16le(out, off + 8 + 2 * i, static_cast<std::uint16_t>(c.temperature->temperatures_c[i]));
    }
    ++num_tlvs;
  }
  std::size_t total = out.size() - begin;
  if (c.pad_to_32_bytes && total % kTiMmwavePaddingMultiple != 0) {
    total += kTiMmwavePaddingMultiple - total % kTiMmwavePaddingMultiple;
    out.resize(begin + total, std::byte{0x0F});  // the SDK pads with 0x0F (unverified); any value is accepted
  }
  const std::span<std::byte> h(out.data() + begin, kTiMmwaveHeaderBytes);
  for (std::size_t i = 0; i < kTiMmwaveMagicWord.size(); ++i) h[i] = kTiMmwaveMagicWord[i];
  write_u32le(h, 8, c.version);
  write_u32le(h, 12, static_cast<std::uint32_t>(total));
  write_u32le(h, 16, c.platform);
  write_u32le(h, 20, c.frame_number);
  write_u32le(h, 24, c.time_cpu_cycles);
  write_u32le(h, 28, static_cast<std::uint32_t>(n));
  write_u32le(h, 32, num_tlvs);
  write_u32le(h, 36, c.subframe_number);
}

}  // namespace cairn::drivers
