// Decode throughput of the CAN track-encoder path: candump line parsing on a real log, and
// wire frame → TrackEncoderSample decoding of a CANopen TPDO stream. Reference rates: a track encoder
// pair at 100 Hz is 200 frames/s (plus SYNC); a saturated 1 Mbit/s bus carries ≈ 8 000 frames/s.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cairn/drivers/can/candump_log.h"
#include "cairn/drivers/can/track_encoder_decoder.h"

namespace cairn::drivers {
namespace {

constexpr double kEncoderStreamFramesPerS = 200.0;
constexpr double kFullBusFramesPerS = 8000.0;

std::vector<std::string> real_log_lines() {
  const std::filesystem::path path =
      std::filesystem::path(CAIRN_SHARED_DATA_DIR) / "candump-tetra-aero-drone" / "candump-2024-10-09_162129.log";
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void set_rates(benchmark::State& state, std::int64_t frames) {
  state.SetItemsProcessed(frames);
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["x_2x100Hz_encoders"] =
      benchmark::Counter(static_cast<double>(frames) / kEncoderStreamFramesPerS, benchmark::Counter::kIsRate);
  state.counters["x_1Mbit_bus"] =
      benchmark::Counter(static_cast<double>(frames) / kFullBusFramesPerS, benchmark::Counter::kIsRate);
}

void BM_ParseCandumpLineRealLog(benchmark::State& state) {
  const std::vector<std::string> lines = real_log_lines();
  if (lines.empty()) {
    state.SkipWithError("candump-tetra-aero-drone log missing");
    return;
  }
  std::int64_t frames = 0;
  std::uint64_t checksum = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < lines.size(); ++i) {
      auto parsed = parse_candump_line(lines[i], i + 1);
      if (parsed.ok()) checksum += parsed->record.frame.data[0];
    }
    frames += static_cast<std::int64_t>(lines.size());
  }
  benchmark::DoNotOptimize(checksum);
  set_rates(state, frames);
}
BENCHMARK(BM_ParseCandumpLineRealLog);

void BM_DecodeCanopenTpdoWireFrames(benchmark::State& state) {
  CanopenTpdoPreset preset;
  preset.left_node_id = 1;
  preset.right_node_id = 2;
  preset.gear_ratio = 30;
  const TrackEncoderConfig config = make_canopen_tpdo_config(preset);
  // One control cycle: SYNC, TPDO1 of both nodes (position, velocity), one unrelated frame.
  std::vector<std::array<std::byte, 16>> wire;
  const auto add = [&](CanFrame f) {
    std::array<std::byte, 16> bytes{};
    (void)encode_wire_frame(f, bytes);
    wire.push_back(bytes);
  };
  for (int k = 0; k < 256; ++k) {
    CanFrame sync;
    sync.id = 0x080;
    add(sync);
    for (std::uint32_t node : {1U, 2U}) {
      CanFrame pdo;
      pdo.id = 0x180 + node;
      pdo.len = 8;
      const std::uint32_t position = 2147480000U + static_cast<std::uint32_t>(k) * 3000U;  // wraps INT32_MAX
      const std::uint32_t velocity = 300000U + static_cast<std::uint32_t>(k);
      for (int i = 0; i < 4; ++i) {
        pdo.data[i] = static_cast<std::uint8_t>(position >> (8 * i));
        pdo.data[4 + i] = static_cast<std::uint8_t>(velocity >> (8 * i));
      }
      add(pdo);
    }
    CanFrame other;
    other.id = 0x123;
    other.len = 2;
    add(other);
  }
  TrackEncoderDecoder decoder(config);
  std::int64_t frames = 0;
  std::int64_t samples = 0;
  Time t = Time::from_ns(0);
  for (auto _ : state) {
    for (const auto& bytes : wire) {
      t += Duration::microseconds(250);
      auto sample = decoder.decode(std::span<const std::byte>(bytes), t);
      if (sample.ok() && sample->has_value()) ++samples;
    }
    frames += static_cast<std::int64_t>(wire.size());
  }
  benchmark::DoNotOptimize(samples);
  set_rates(state, frames);
}
BENCHMARK(BM_DecodeCanopenTpdoWireFrames);

}  // namespace
}  // namespace cairn::drivers

BENCHMARK_MAIN();
