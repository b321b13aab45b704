// `cairn decode --sensor ti-mmwave INPUT --json OUT`: parses a raw TI mmWave data-UART byte stream
// (out-of-box demo, SDK 3.x) and writes a JSON array with one object per frame:
//   {"frame_number", "subframe_number", "time_cpu_cycles", "num_detected_objects",
//    "detections": [{"x","y","z","doppler","snr_db","noise_db"}, ...]}
// Positions in metres in the TI sensor frame (y boresight, x right, z up), doppler in m/s (positive
// = receding); snr_db / noise_db are the wire values (0.1 dB steps), null without a side-info TLV.
// Exit code 1 when any frame was rejected or truncated, or bytes outside frames were skipped.

#include <array>
#include <cmath>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/drivers/radar/ti_mmwave_stream_parser.h"
#include "decode_command.h"

namespace cairn::cli {
namespace {

using Json = nlohmann::ordered_json;

Json tenth_db(float db) {
  if (!std::isfinite(db)) return nullptr;
  return std::round(static_cast<double>(db) * 10.0) / 10.0;
}

Json frame_json(const drivers::TiMmwaveFrame& f) {
  Json dets = Json::array();
  for (const RadarDetection& d : f.detections.detections) {
    dets.push_back(Json{{"x", d.position_m.x()},
                        {"y", d.position_m.y()},
                        {"z", d.position_m.z()},
                        {"doppler", d.doppler_m_s},
                        {"snr_db", tenth_db(d.snr_db)},
                        {"noise_db", tenth_db(d.noise_db)}});
  }
  return Json{{"frame_number", f.header.frame_number},
              {"subframe_number", f.header.subframe_number},
              {"time_cpu_cycles", f.header.time_cpu_cycles},
              {"num_detected_objects", f.header.num_detected_objects},
              {"detections", std::move(dets)}};
}

}  // namespace

int decode_ti_mmwave(const DecodeArguments& a) {
  if (!a.json || a.csv || a.ouster_digest || a.metadata || a.calibration) {
    fmt::print(stderr, "cairn decode: --sensor ti-mmwave supports --json OUT only\n");
    return 2;
  }
  std::ifstream in(a.input, std::ios::binary);
  if (!in) {
    fmt::print(stderr, "cairn decode: cannot open {}\n", a.input.string());
    return 1;
  }
  std::ofstream out(*a.json);
  if (!out) {
    fmt::print(stderr, "cairn decode: cannot write {}\n", a.json->string());
    return 1;
  }
  drivers::TiMmwaveStreamParser parser(drivers::TiMmwaveStreamOptions{{}, 0});
  std::array<char, 65536> buf{};
  Json frames = Json::array();
  while (in) {
    in.read(buf.data(), buf.size());
    const auto n = static_cast<std::size_t>(in.gcount());
    if (n == 0) break;
    parser.push(std::as_bytes(std::span<const char>(buf.data(), n)), Time());
    while (const drivers::TiMmwaveFrame* f = parser.next()) frames.push_back(frame_json(*f));
  }
  out << frames.dump(1) << '\n';
  out.close();
  if (!out) {
    fmt::print(stderr, "cairn decode: write to {} failed\n", a.json->string());
    return 1;
  }
  const auto& c = parser.counters();
  const std::size_t leftover = parser.buffered_bytes();
  fmt::print(stderr, "cairn decode: {} frames, {} rejected, {} truncated, {} bytes skipped, {} bytes incomplete at the end, {} frame-number gaps\n",
             c.frames, c.total_rejected(), c.truncated_frames, c.garbage_bytes, leftover, c.frame_number_gaps);
  for (std::size_t i = 1; i < c.rejected.size(); ++i) {
    if (c.rejected[i] != 0) {
      fmt::print(stderr, "  rejected ({}): {}\n", drivers::to_string(static_cast<drivers::TiMmwaveFrameStatus>(i)), c.rejected[i]);
    }
  }
  return c.total_rejected() == 0 && c.truncated_frames == 0 && c.garbage_bytes == 0 && leftover == 0 ? 0 : 1;
}

}  // namespace cairn::cli
