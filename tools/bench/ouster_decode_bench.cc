// Ouster decode throughput: packets → OusterLidarScan (OusterScanBatcher), with and without the
// range → XYZ projection of every pixel (OusterXyzLut::project).
//  * RealOs0_128_Rng15: the real OS-0-128 capture of ouster-sdk-test-pcaps (1024x10,
//    RNG15_RFL8_NIR8, 64 packets = one frame).
//  * Os0_128_Rng19_2048x10: no 2048x10 RNG19 capture is available, so the real OS-0-128 frame is
//    re-encoded as RNG19_RFL8_SIG16_NIR16 packets (12-byte pixels, 24 832 B each) at W = 2048, every
//    real column used twice (128 packets per frame) — real values, the target format.
// The scan storage is handed back with recycle() as a live consumer would.
// Counter x_realtime = decoded frames per second / the mode's 10 frames per second.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <vector>

#include "cairn/drivers/ouster/ouster_capture.h"
#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/drivers/ouster/ouster_scan_batcher.h"
#include "cairn/drivers/ouster/ouster_xyz.h"

namespace {

using namespace cairn::drivers;
namespace fs = std::filesystem;

const fs::path kDir = fs::path(CAIRN_SHARED_DATA_DIR) / "ouster-sdk-test-pcaps";

struct Stream {
  OusterMetadata md;
  std::vector<std::vector<std::byte>> packets;
  bool ok = false;
};

const Stream& real_os0_128() {
  static const Stream s = [] {
    Stream out;
    const fs::path json = kDir / "OS-0-128-U1_v2.3.0_1024x10.json";
    const fs::path pcap = kDir / "OS-0-128-U1_v2.3.0_1024x10.pcap";
    if (!fs::exists(json) || !fs::exists(pcap)) return out;
    out.md = load_ouster_metadata(json);
    auto cap = read_ouster_capture(pcap.string(), out.md.udp_port_lidar, out.md.udp_port_imu);
    if (!cap) return out;
    out.packets = std::move(cap->lidar_packets);
    out.ok = !out.packets.empty();
    return out;
  }();
  return s;
}

void put(std::vector<std::byte>& packet, std::size_t off, std::uint64_t v, std::size_t n) {
  std::byte* b = packet.data();
  if (b == nullptr || off + n > packet.size()) return;
  for (std::size_t i = 0; i < n; ++i) b[off + i] = static_cast<std::byte>((v >> (8 * i)) & 0xFF);
}

const Stream& rng19_2048() {
  static const Stream s = [] {
    Stream out;
    const Stream& real = real_os0_128();
    if (!real.ok) return out;
    auto real_format = OusterPacketFormat::from_metadata(real.md);
    OusterScanBatcher batcher(*real_format, real.md.columns_per_frame);
    for (const auto& p : real.packets) (void)batcher.add_packet(p);
    const auto scan = batcher.flush();
    if (!scan) return out;
    out.md = real.md;
    out.md.columns_per_frame = 2048;
    out.md.lidar_mode = "2048x10";
    out.md.udp_profile_lidar = OusterLidarProfile::kRng19Rfl8Sig16Nir16;
    out.md.udp_profile_lidar_name = "RNG19_RFL8_SIG16_NIR16";
    for (auto& shift : out.md.pixel_shift_by_row) shift *= 2;
    auto f = OusterPacketFormat::from_metadata(out.md);
    const int h = out.md.pixels_per_column;
    const auto& range = *scan->field(OusterField::kRange);
    const auto& refl = *scan->field(OusterField::kReflectivity);
    const auto& nir = *scan->field(OusterField::kNearIr);
    for (int first = 0; first < 2048; first += 16) {
      std::vector<std::byte> p(f->packet_size());
      put(p, 0, 1, 2);
      put(p, 2, scan->frame_id, 2);
      put(p, 4, scan->init_id, 3);
      for (int c = 0; c < 16; ++c) {
        const int m = first + c;
        const std::size_t src = static_cast<std::size_t>(m / 2);
        const std::size_t base = f->packet_header_size() + static_cast<std::size_t>(c) * f->column_size();
        put(p, base, scan->timestamp_ns[src] + static_cast<std::uint64_t>(m % 2) * 48828U, 8);
        put(p, base + 8, static_cast<std::uint64_t>(m), 2);
        put(p, base + 10, 1, 2);
        for (int r = 0; r < h; ++r) {
          const std::size_t i = static_cast<std::size_t>(r) * 1024U + src;
          const std::size_t px = f->pixel_offset(c, r);
          put(p, px, range[i], 4);
          put(p, px + 4, refl[i], 1);
          put(p, px + 6, nir[i] / 2, 2);  // a plausible signal value
          put(p, px + 8, nir[i], 2);
        }
      }
      out.packets.push_back(std::move(p));
    }
    out.ok = true;
    return out;
  }();
  return s;
}

void run(benchmark::State& state, const Stream& s, bool with_xyz) {
  if (!s.ok) {
    state.SkipWithError("Ouster capture missing under CAIRN_SHARED_DATA_DIR");
    return;
  }
  auto format = OusterPacketFormat::from_metadata(s.md);
  OusterScanBatcher batcher(*format, s.md.columns_per_frame);
  const OusterXyzLut lut(s.md);
  std::vector<float> xyz(3 * static_cast<std::size_t>(s.md.columns_per_frame) * static_cast<std::size_t>(s.md.pixels_per_column));
  std::int64_t frames = 0;
  for (auto _ : state) {
    for (const auto& p : s.packets) {
      auto r = batcher.add_packet(p);
      benchmark::DoNotOptimize(r);
    }
    auto scan = batcher.flush();
    if (with_xyz) lut.project(*scan->field(OusterField::kRange), xyz);
    benchmark::DoNotOptimize(xyz.data());
    benchmark::DoNotOptimize(scan);
    batcher.recycle(std::move(*scan));
    ++frames;
  }
  state.SetItemsProcessed(frames * static_cast<std::int64_t>(s.packets.size()));
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(frames) / s.md.mode_fps, benchmark::Counter::kIsRate);
}

void BM_RealOs0_128_Rng15_1024x10_Batch(benchmark::State& st) { run(st, real_os0_128(), false); }
void BM_RealOs0_128_Rng15_1024x10_BatchXyz(benchmark::State& st) { run(st, real_os0_128(), true); }
void BM_Os0_128_Rng19_2048x10_Batch(benchmark::State& st) { run(st, rng19_2048(), false); }
void BM_Os0_128_Rng19_2048x10_BatchXyz(benchmark::State& st) { run(st, rng19_2048(), true); }

BENCHMARK(BM_RealOs0_128_Rng15_1024x10_Batch)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RealOs0_128_Rng15_1024x10_BatchXyz)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Os0_128_Rng19_2048x10_Batch)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Os0_128_Rng19_2048x10_BatchXyz)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
