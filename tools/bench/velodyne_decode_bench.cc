// Velodyne decode throughput on real captures (goal: VLP-16 ≥ 200× the sensor's 754 packets/s on one
// core) and sweep assembly (rotation cut, and the actuated tilted mount into the base frame).
// Reports packets/s and `x_realtime` = packets/s ÷ the sensor's packet rate.
//   cairn_bench_velodyne_decode --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "cairn/drivers/pcap/pcap_reader.h"
#include "cairn/drivers/rosbag2/cdr_messages.h"
#include "cairn/drivers/rosbag2/rosbag2_reader.h"
#include "cairn/drivers/velodyne/actuated_sweep_assembler.h"
#include "cairn/drivers/velodyne/actuator_angle_model.h"
#include "cairn/drivers/velodyne/sweep_assembler.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"

namespace cairn::drivers {
namespace {

struct Packet {
  Time time;
  std::vector<std::byte> bytes;
};

// VeloView VLP-16 capture (single strongest, 754 packets/s), data port only.
const std::vector<Packet>& vlp16_capture() {
  static const std::vector<Packet> packets = [] {
    std::vector<Packet> out;
    auto reader = PcapReader::open(std::string(CAIRN_SHARED_DATA_DIR) +
                                   "/velodyne-veloview-testdata/vlp-16-test-90deg-1-50-frames.pcap");
    if (!reader) return out;
    (void)(*reader)->for_each([&](const UdpDatagram& d) {
      if (d.dst_port == 2368 && d.payload.size() == 1206) out.push_back({d.capture_time, {d.payload.begin(), d.payload.end()}});
    });
    return out;
  }();
  return packets;
}

// nebula VLP-16 bag (dual return, 1508 packets/s).
const std::vector<Packet>& vlp16_dual_bag() {
  static const std::vector<Packet> packets = [] {
    std::vector<Packet> out;
    auto reader = Rosbag2Reader::open(std::string(CAIRN_SHARED_DATA_DIR) +
                                      "/nebula-decoder-ground-truth/velodyne/vlp16/1673400471837873222");
    if (!reader) return out;
    (void)(*reader)->for_each([&](const Rosbag2Message& m) {
      auto scan = parse_velodyne_scan_cdr(m.data);
      if (!scan) return;
      for (const auto& p : scan->packets) out.push_back({p.stamp, {p.data.begin(), p.data.end()}});
    });
    return out;
  }();
  return packets;
}

void report(benchmark::State& state, std::size_t packets_per_iteration, double sensor_rate) {
  const double packets = static_cast<double>(state.iterations()) * static_cast<double>(packets_per_iteration);
  state.SetItemsProcessed(static_cast<std::int64_t>(packets));
  state.counters["packets_per_s"] = benchmark::Counter(packets, benchmark::Counter::kIsRate);
  state.counters["x_realtime"] = benchmark::Counter(packets / sensor_rate, benchmark::Counter::kIsRate);
}

void decode_bench(benchmark::State& state, const std::vector<Packet>& packets, double sensor_rate) {
  if (packets.empty()) {
    state.SkipWithError("capture missing");
    return;
  }
  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  std::vector<VelodynePoint> points;
  points.reserve(VelodynePacketDecoder::kMaxPointsPerPacket);
  for (auto _ : state) {
    for (const Packet& p : packets) {
      points.clear();
      auto info = decoder.decode(p.bytes, VelodyneReturnSelection::kAll, points);
      benchmark::DoNotOptimize(info);
      benchmark::DoNotOptimize(points.data());
    }
  }
  report(state, packets.size(), sensor_rate);
}

void BM_Vlp16DecodeVeloViewCapture(benchmark::State& state) { decode_bench(state, vlp16_capture(), 754.0); }
BENCHMARK(BM_Vlp16DecodeVeloViewCapture)->Unit(benchmark::kMillisecond);

void BM_Vlp16DecodeNebulaDualReturn(benchmark::State& state) { decode_bench(state, vlp16_dual_bag(), 1508.0); }
BENCHMARK(BM_Vlp16DecodeNebulaDualReturn)->Unit(benchmark::kMillisecond);

// Decode + rotation cut into PointClouds.
void BM_Vlp16DecodeAndSweepAssembly(benchmark::State& state) {
  const auto& packets = vlp16_capture();
  if (packets.empty()) {
    state.SkipWithError("capture missing");
    return;
  }
  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  std::vector<VelodynePoint> points;
  points.reserve(VelodynePacketDecoder::kMaxPointsPerPacket);
  std::size_t sweeps = 0;
  const SweepAssembler::SweepCallback count = [&](const PointCloud& c, const SweepStats&) {
    benchmark::DoNotOptimize(c.size());
    ++sweeps;
  };
  for (auto _ : state) {
    SweepAssembler assembler;
    for (const Packet& p : packets) {
      points.clear();
      (void)decoder.decode(p.bytes, VelodyneReturnSelection::kAll, points);
      assembler.add_packet(p.time, points, count);
    }
    assembler.flush(count);
  }
  state.counters["sweeps"] = static_cast<double>(sweeps) / static_cast<double>(state.iterations());
  report(state, packets.size(), 754.0);
}
BENCHMARK(BM_Vlp16DecodeAndSweepAssembly)->Unit(benchmark::kMillisecond);

// Decode + actuated tilted mount (45°, 0.5 Hz, index pulses every 2 s) into base-frame half-turn sweeps.
void BM_Vlp16DecodeAndActuatedSweepAssembly(benchmark::State& state) {
  const auto& packets = vlp16_capture();
  if (packets.empty()) {
    state.SkipWithError("capture missing");
    return;
  }
  const VelodynePacketDecoder decoder(VelodyneCalibration::builtin(VelodyneModel::kVlp16));
  std::vector<VelodynePoint> points;
  points.reserve(VelodynePacketDecoder::kMaxPointsPerPacket);
  ActuatedSweepAssemblerOptions options;
  options.base_from_actuator = Rigid3d::from_translation_rpy({0.10, 0.0, 0.45}, 0, 0, 0);
  options.base_from_sensor_at_zero = Rigid3d::from_translation_rpy({0.10, 0.0, 0.55}, 0, M_PI / 4, 0);
  // One assembler for the whole run, as in cairnd (its buffers are reused): every iteration replays
  // the capture shifted to follow the previous one.
  ActuatorAngleModel angles;
  ActuatedSweepAssembler assembler(options);
  const auto sink = [](const PointCloud& c, const ActuatedSweepStats&) { benchmark::DoNotOptimize(c.size()); };
  const Duration span = packets.back().time - packets.front().time + Duration::microseconds(1327);
  Duration shift = Duration::nanoseconds(0);
  Time next_pulse = packets.front().time;
  for (auto _ : state) {
    for (const Packet& p : packets) {
      const Time t = p.time + shift;
      while (next_pulse <= t) {
        (void)angles.add_index_pulse(next_pulse);
        next_pulse += Duration::seconds(2.0);
      }
      points.clear();
      (void)decoder.decode(p.bytes, VelodyneReturnSelection::kAll, points);
      assembler.add_packet(t, points, angles, sink);
    }
    shift += span;
  }
  (void)angles.add_index_pulse(next_pulse);
  assembler.flush(angles, sink);
  state.counters["sweeps"] = static_cast<double>(assembler.sweeps_emitted());
  report(state, packets.size(), 754.0);
}
BENCHMARK(BM_Vlp16DecodeAndActuatedSweepAssembly)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cairn::drivers
BENCHMARK_MAIN();
