// `cairn decode --sensor xsens INPUT --json OUT`: parses a raw MTi serial byte stream (Xbus frames) and
// writes a JSON array with one object per MTData2 message. Keys are the data identifier names of
// protocols.md §3.5 in wire order; vectors and matrices are flat arrays in wire order, one-value outputs
// plain numbers, UtcTime / GnssPvtData / GnssSatInfo objects. Floating-point values are written in their
// shortest round-trip form of the decoded double, so float32 inputs reproduce exactly.
// Exit code 1 when any frame was rejected, bytes were skipped or an MTData2 payload was truncated or
// held malformed packets; unknown data identifiers are counted but do not fail the decode.

#include <array>
#include <cstdio>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_mtdata2_decoder.h"
#include "decode_command.h"

namespace cairn::cli {
namespace {

using drivers::XsensMtData2;
using Json = nlohmann::ordered_json;

template <std::size_t N>
Json real_json(const std::optional<drivers::XsensReal<N>>& field) {
  if constexpr (N == 1) {
    return field->values[0];
  } else {
    Json a = Json::array();
    for (const double v : field->values) a.push_back(v);
    return a;
  }
}

Json utc_json(const drivers::XsensUtcTime& t) {
  return Json{{"ns", t.nanoseconds}, {"year", t.year},     {"month", t.month},   {"day", t.day},
              {"hour", t.hour},      {"minute", t.minute}, {"second", t.second}, {"flags", t.flags}};
}

Json pvt_json(const drivers::XsensGnssPvt& p) {
  return Json{{"iTOW", p.itow_ms},
              {"year", p.year},
              {"month", p.month},
              {"day", p.day},
              {"hour", p.hour},
              {"min", p.minute},
              {"sec", p.second},
              {"valid", p.valid},
              {"tAcc", p.time_accuracy_ns},
              {"nano", p.nano_ns},
              {"fixType", p.fix_type},
              {"flags", p.flags},
              {"numSV", p.num_sv},
              {"reserved1", p.reserved1},
              {"lon", p.lon_1e7_deg},
              {"lat", p.lat_1e7_deg},
              {"height", p.height_mm},
              {"hMSL", p.height_msl_mm},
              {"hAcc", p.horizontal_accuracy_mm},
              {"vAcc", p.vertical_accuracy_mm},
              {"velN", p.vel_n_mm_s},
              {"velE", p.vel_e_mm_s},
              {"velD", p.vel_d_mm_s},
              {"gSpeed", p.ground_speed_mm_s},
              {"headMot", p.heading_of_motion_1e5_deg},
              {"sAcc", p.speed_accuracy_mm_s},
              {"headAcc", p.heading_accuracy_1e5_deg},
              {"headVeh", p.heading_of_vehicle_1e5_deg},
              {"gdop", p.gdop},
              {"pdop", p.pdop},
              {"tdop", p.tdop},
              {"vdop", p.vdop},
              {"hdop", p.hdop},
              {"ndop", p.ndop},
              {"edop", p.edop}};
}

Json sat_info_json(const drivers::XsensGnssSatInfo& s) {
  Json sats = Json::array();
  for (std::size_t i = 0; i < s.satellite_count; ++i) {
    const auto& v = s.satellites[i];
    sats.push_back(Json{{"gnssId", v.gnss_id}, {"svId", v.sv_id}, {"cno", v.cno_dbhz}, {"flags", v.flags}});
  }
  return Json{{"iTOW", s.itow_ms}, {"numSvs", s.num_svs}, {"satellites", std::move(sats)}};
}

Json raw_json(const drivers::XsensRawAccGyrMagTemp& r) {
  Json a = Json::array();
  for (const std::uint16_t v : r.values) a.push_back(v);
  a.push_back(r.temperature);
  return a;
}

// The value of one packet of `m`, identified by its XDI.
Json field_json(const XsensMtData2& m, std::uint16_t xdi) {
  using drivers::XsensDataId;
  switch (static_cast<XsensDataId>(drivers::xsens_data_type(xdi))) {
    case XsensDataId::kTemperature: return real_json(m.temperature);
    case XsensDataId::kUtcTime: return utc_json(*m.utc_time);
    case XsensDataId::kPacketCounter: return *m.packet_counter;
    case XsensDataId::kItow: return *m.itow;
    case XsensDataId::kSampleTimeFine: return *m.sample_time_fine;
    case XsensDataId::kSampleTimeCoarse: return *m.sample_time_coarse;
    case XsensDataId::kQuaternion: return real_json(m.quaternion);
    case XsensDataId::kRotationMatrix: return real_json(m.rotation_matrix);
    case XsensDataId::kEulerAngles: return real_json(m.euler_angles);
    case XsensDataId::kBaroPressure: return *m.baro_pressure;
    case XsensDataId::kDeltaV: return real_json(m.delta_v);
    case XsensDataId::kAcceleration: return real_json(m.acceleration);
    case XsensDataId::kFreeAcceleration: return real_json(m.free_acceleration);
    case XsensDataId::kAccelerationHr: return real_json(m.acceleration_hr);
    case XsensDataId::kAltitudeEllipsoid: return real_json(m.altitude_ellipsoid);
    case XsensDataId::kPositionEcef: return real_json(m.position_ecef);
    case XsensDataId::kLatLon: return real_json(m.lat_lon);
    case XsensDataId::kGnssPvtData: return pvt_json(*m.gnss_pvt_data);
    case XsensDataId::kGnssSatInfo: return sat_info_json(*m.gnss_sat_info);
    case XsensDataId::kRateOfTurn: return real_json(m.rate_of_turn);
    case XsensDataId::kDeltaQ: return real_json(m.delta_q);
    case XsensDataId::kRateOfTurnHr: return real_json(m.rate_of_turn_hr);
    case XsensDataId::kRawAccGyrMagTemp: return raw_json(*m.raw_acc_gyr_mag_temp);
    case XsensDataId::kMagneticField: return real_json(m.magnetic_field);
    case XsensDataId::kVelocityXyz: return real_json(m.velocity_xyz);
    case XsensDataId::kStatusByte: return *m.status_byte;
    case XsensDataId::kStatusWord: return *m.status_word;
  }
  return nullptr;
}

Json message_json(const XsensMtData2& m) {
  Json object = Json::object();
  for (std::size_t i = 0; i < m.order_size(); ++i) {
    const char* name = drivers::xsens_data_id_name(m.order[i]);
    if (name != nullptr) object[name] = field_json(m, m.order[i]);
  }
  return object;
}

class JsonWriter final : public drivers::XbusFrameSink {
 public:
  explicit JsonWriter(std::ofstream& out) : out_(out) {}
  void on_frame(const drivers::XbusFrame& frame) override {
    if (frame.mid != drivers::xbus_mid::kMtData2) {
      ++other_frames_;
      return;
    }
    const drivers::XsensMtData2Report report = drivers::decode_xsens_mtdata2(frame.payload, message_);
    counters_.add(report);
    if (report.truncated && first_problem_.empty()) {
      first_problem_ = fmt::format("MTData2 at byte {}: packet at payload offset {} runs past the payload",
                                   frame.stream_offset, report.truncated_at);
    } else if (report.bad_size_packets > 0 && first_problem_.empty()) {
      first_problem_ = fmt::format("MTData2 at byte {}: XDI 0x{:04X} has a size that does not fit its precision",
                                   frame.stream_offset, report.first_bad_size_xdi);
    }
    out_ << (written_ == 0 ? "[\n" : ",\n") << message_json(message_).dump();
    ++written_;
  }
  void on_rejection(const drivers::XbusRejection& r) override {
    if (first_rejection_.empty()) {
      first_rejection_ = fmt::format("frame at byte {} rejected: {}", r.stream_offset, drivers::to_string(r.reason));
    }
  }
  void close() { out_ << (written_ == 0 ? "[]\n" : "\n]\n"); }

  std::uint64_t written() const { return written_; }
  std::uint64_t other_frames() const { return other_frames_; }
  const drivers::XsensMtData2Counters& counters() const { return counters_; }
  const std::string& first_problem() const { return first_problem_; }
  const std::string& first_rejection() const { return first_rejection_; }

 private:
  std::ofstream& out_;
  XsensMtData2 message_;
  drivers::XsensMtData2Counters counters_;
  std::uint64_t written_ = 0;
  std::uint64_t other_frames_ = 0;
  std::string first_problem_;
  std::string first_rejection_;
};

}  // namespace

int decode_xsens(const DecodeArguments& a) {
  if (!a.json || a.csv || a.ouster_digest || a.metadata || a.calibration) {
    fmt::print(stderr, "cairn decode --sensor xsens: only --json OUT is supported (no --csv, --ouster-digest, "
                       "--metadata, --calibration)\n");
    return 2;
  }
  std::ifstream in(a.input, std::ios::binary);
  if (!in) {
    fmt::print(stderr, "cairn decode: cannot open {}\n", a.input.string());
    return 1;
  }
  std::ofstream out(*a.json, std::ios::binary | std::ios::trunc);
  if (!out) {
    fmt::print(stderr, "cairn decode: cannot write {}\n", a.json->string());
    return 1;
  }
  drivers::XbusFrameParser parser;
  JsonWriter writer(out);
  std::array<char, 4096> chunk{};
  while (in.read(chunk.data(), chunk.size()) || in.gcount() > 0) {
    parser.feed(std::as_bytes(std::span<const char>(chunk.data(), static_cast<std::size_t>(in.gcount()))), writer);
  }
  parser.finish(writer);
  writer.close();
  out.close();
  if (!out) {
    fmt::print(stderr, "cairn decode: writing {} failed\n", a.json->string());
    return 1;
  }

  const auto& pc = parser.counters();
  const auto& mc = writer.counters();
  fmt::print("xsens: {} bytes, {} frames, {} MTData2 messages written to {}; {} other frames, {} frames rejected, "
             "{} bytes skipped, {} unknown / {} malformed data packets, {} truncated messages\n",
             pc.bytes_fed, pc.frames, writer.written(), a.json->string(), writer.other_frames(), pc.total_rejected(),
             pc.bytes_skipped, mc.unknown_packets, mc.bad_size_packets, mc.truncated_messages);
  bool complete = true;
  if (pc.total_rejected() > 0 || pc.bytes_skipped > 0) {
    fmt::print(stderr, "cairn decode: {} frames rejected, {} bytes outside frames{}{}\n", pc.total_rejected(),
               pc.bytes_skipped, writer.first_rejection().empty() ? "" : "; first: ", writer.first_rejection());
    complete = false;
  }
  if (mc.truncated_messages > 0 || mc.bad_size_packets > 0) {
    fmt::print(stderr, "cairn decode: {}\n", writer.first_problem());
    complete = false;
  }
  return complete ? 0 : 1;
}

}  // namespace cairn::cli
