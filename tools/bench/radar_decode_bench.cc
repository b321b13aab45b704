// Radar decode throughput. TI mmWave: a typical out-of-box demo frame with 100 detections, side info
// and a 256-bin range profile, through the stream parser in 64-byte UART chunks (frames/s; the
// device sends 10–30 frames/s). Continental ARS548: the real detection list from
// nebula-decoder-ground-truth when the sqlite3 CLI can read it, else a synthetic 308-detection list.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "cairn/drivers/radar/continental_ars548.h"
#include "cairn/drivers/radar/continental_ars548_layout.h"
#include "cairn/drivers/radar/radar_point_cloud.h"
#include "cairn/drivers/radar/ti_mmwave_frame_encoder.h"
#include "cairn/drivers/radar/ti_mmwave_stream_parser.h"

namespace {

using namespace cairn;
using namespace cairn::drivers;

std::vector<std::byte> typical_ti_stream(std::size_t frames) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-5.0F, 5.0F);
  std::vector<std::byte> out;
  for (std::size_t f = 0; f < frames; ++f) {
    TiMmwaveFrameContent c;
    c.frame_number = static_cast<std::uint32_t>(f);
    for (int i = 0; i < 100; ++i) {
      RadarDetection d;
      d.position_m = {u(rng), u(rng) + 5.0F, u(rng) * 0.3F};
      d.doppler_m_s = u(rng) * 0.2F;
      d.snr_db = 15.0F;
      d.noise_db = 3.0F;
      c.detections.push_back(d);
    }
    c.range_profile.assign(256, 1000);
    c.stats = TiMmwaveStats{};
    encode_ti_mmwave_frame(c, out);
  }
  return out;
}

void BM_TiMmwaveStream100Detections(benchmark::State& state) {
  constexpr std::size_t kFrames = 64;
  const std::vector<std::byte> stream = typical_ti_stream(kFrames);
  TiMmwaveStreamParser parser;
  PointCloud cloud;
  std::size_t frames = 0;
  for (auto _ : state) {
    for (std::size_t off = 0; off < stream.size(); off += 64) {
      parser.push(std::span<const std::byte>(stream.data() + off, std::min<std::size_t>(64, stream.size() - off)), Time());
      while (const TiMmwaveFrame* f = parser.next()) {
        radar_detections_to_point_cloud(f->detections, "radar", cloud);
        benchmark::DoNotOptimize(cloud.size());
        ++frames;
      }
    }
  }
  if (parser.counters().total_rejected() != 0 || frames != kFrames * state.iterations()) state.SkipWithError("decode failed");
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["x_realtime_30Hz"] = benchmark::Counter(static_cast<double>(frames) / 30.0, benchmark::Counter::kIsRate);
  state.SetBytesProcessed(static_cast<std::int64_t>(stream.size()) * state.iterations());
}
BENCHMARK(BM_TiMmwaveStream100Detections);

std::vector<std::byte> ars548_detection_list() {
  const std::string db3 = std::string(CAIRN_SHARED_DATA_DIR) +
                          "/nebula-decoder-ground-truth/continental_radar/ars548/1708578204/1708578204.db3";
  // The second bag message holds the detection list; its UDP payload is the last 35336 bytes.
  const std::string cmd = "sqlite3 -readonly '" + db3 + "' \"select hex(data) from messages order by timestamp\" 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
  std::string line;
  if (pipe) {
    std::vector<char> buf(1 << 17);
    while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe.get()) != nullptr) {
      line += buf.data();
      if (line.back() != '\n') continue;
      line.pop_back();
      const std::size_t want = 2 * ars548_layout::kDetectionListBytes;
      if (line.size() >= want) {
        std::vector<std::byte> p(ars548_layout::kDetectionListBytes);
        const std::string hex = line.substr(line.size() - want);
        for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<std::byte>(std::stoi(hex.substr(2 * i, 2), nullptr, 16));
        Ars548PacketKind kind;
        if (classify_continental_ars548_packet(p, kind) == Ars548Status::kOk && kind == Ars548PacketKind::kDetectionList) return p;
      }
      line.clear();
    }
  }
  std::vector<std::byte> p(ars548_layout::kDetectionListBytes, std::byte{0});
  p[2] = std::byte{0x01};
  p[3] = std::byte{0x50};
  p[6] = std::byte{0x8A};
  p[ars548_layout::kNumberOfDetections + 2] = std::byte{0x01};
  p[ars548_layout::kNumberOfDetections + 3] = std::byte{0x34};  // 308
  return p;
}

void BM_Ars548DetectionList(benchmark::State& state) {
  const std::vector<std::byte> packet = ars548_detection_list();
  Ars548DetectionList list;
  RadarDetections dets;
  for (auto _ : state) {
    if (decode_continental_ars548_detection_list(packet, list) != Ars548Status::kOk) state.SkipWithError("decode failed");
    continental_ars548_to_radar_detections(list, Time(), dets);
    benchmark::DoNotOptimize(dets.detections.data());
  }
  state.counters["detections"] = static_cast<double>(list.detections.size());
  state.counters["lists_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  // ARS548 cycle time is 50–100 ms (min_cycle_time_ms in nebula's configuration limits): 20 Hz at most.
  state.counters["x_realtime_20Hz"] = benchmark::Counter(static_cast<double>(state.iterations()) / 20.0, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Ars548DetectionList);

}  // namespace

BENCHMARK_MAIN();
