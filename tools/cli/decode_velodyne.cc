// `cairn decode --sensor {vlp16,vlp32c,hdl32e} INPUT.pcap [--calibration FILE] --csv OUT`.
//
// Data packets: UDP datagrams to port 2368, or of 1206 bytes on any port (captures with remapped
// ports). Position packets (port 8308, 512 bytes) are counted, not written. Every return is written
// (dual-return captures give both returns of a firing; identical pairs once).
//
// CSV columns: x,y,z (m, sensor frame, ROS axes: x forward, y left, z up), intensity (reflectivity
// byte), ring (0 = lowest beam), azimuth_deg, distance_m, time_s.
// Time base of time_s: the packet's µs-past-the-hour counter placed in the hour of the pcap record
// timestamp (the §1.8 rule, within ±30 min of the capture clock), plus the point's firing offset,
// in seconds since the capture's epoch (Unix time for ordinary captures), printed from integer
// nanoseconds so no digit is lost. For a sensor without GPS the counter is free-running: the summary
// then shows a large "sensor clock − capture clock" spread and time_s is only a relative clock.
//
// Exit status: 0 when every data packet decoded, 1 when the input is not a capture, a packet was
// rejected or the output could not be written, 2 for options the Velodyne decoder has no use for.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <iterator>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cairn/drivers/pcap/pcap_reader.h"
#include "cairn/drivers/velodyne/sweep_assembler.h"
#include "cairn/drivers/velodyne/velodyne_calibration.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "cairn/drivers/velodyne/velodyne_time_reconstructor.h"
#include "decode_command.h"

namespace cairn::cli {
namespace {

constexpr std::uint16_t kDataPort = 2368;
constexpr std::uint16_t kPositionPort = 8308;
constexpr std::size_t kDataPacketBytes = 1206;

drivers::VelodyneModel model_for(const std::string& sensor) {
  if (sensor == "vlp32c") return drivers::VelodyneModel::kVlp32c;
  if (sensor == "hdl32e") return drivers::VelodyneModel::kHdl32e;
  return drivers::VelodyneModel::kVlp16;
}

std::string seconds_text(std::int64_t ns) {
  const bool negative = ns < 0;
  const std::uint64_t magnitude = negative ? static_cast<std::uint64_t>(-(ns + 1)) + 1 : static_cast<std::uint64_t>(ns);
  return fmt::format("{}{}.{:09d}", negative ? "-" : "", magnitude / 1'000'000'000ULL, magnitude % 1'000'000'000ULL);
}

const char* return_mode_name(std::uint8_t b) {
  switch (b) {
    case 0x37: return "strongest";
    case 0x38: return "last";
    case 0x39: return "dual";
    default: return "unknown";
  }
}

const char* product_name(std::uint8_t b) {
  switch (b) {
    case 0x21: return "HDL-32E (also early VLP-16 firmware)";
    case 0x22: return "VLP-16";
    case 0x23: return "VLP-32A/B";
    case 0x24: return "Puck Hi-Res";
    case 0x28: return "VLP-32C";
    case 0x31: return "Velarray";
    case 0xA1: return "VLS-128";
    default: return "unknown";
  }
}

struct CsvFile {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file{nullptr, &std::fclose};
  std::string buffer;

  void flush_if_large() {
    if (buffer.size() > (1U << 20)) flush();
  }
  bool flush() {
    const bool ok = std::fwrite(buffer.data(), 1, buffer.size(), file.get()) == buffer.size();
    buffer.clear();
    return ok;
  }
};

}  // namespace

int decode_velodyne(const DecodeArguments& a) {
  if (a.metadata || a.json || a.ouster_digest) {
    fmt::print(stderr, "cairn decode: --sensor {} writes points only: use --csv OUT (and optionally --calibration)\n",
               a.sensor);
    return 2;
  }
  if (!a.csv) {
    fmt::print(stderr, "cairn decode: --sensor {} needs --csv OUT\n", a.sensor);
    return 2;
  }
  const drivers::VelodyneModel model = model_for(a.sensor);
  drivers::VelodyneCalibration calibration = drivers::VelodyneCalibration::builtin(model);
  if (a.calibration) {
    try {
      calibration = drivers::load_velodyne_calibration_yaml(a.calibration->string(), model);
    } catch (const std::exception& e) {
      fmt::print(stderr, "cairn decode: {}\n", e.what());
      return 1;
    }
  }
  auto reader = drivers::PcapReader::open(a.input.string());
  if (!reader) {
    fmt::print(stderr, "cairn decode: {}: {}\n", a.input.string(), reader.error().message);
    return 1;
  }
  CsvFile csv;
  csv.file.reset(std::fopen(a.csv->c_str(), "wb"));
  if (!csv.file) {
    fmt::print(stderr, "cairn decode: cannot write {}\n", a.csv->string());
    return 1;
  }
  csv.buffer = "x,y,z,intensity,ring,azimuth_deg,distance_m,time_s\n";

  const drivers::VelodynePacketDecoder decoder(calibration);
  drivers::SweepAssembler assembler;
  std::vector<drivers::VelodynePoint> points;
  points.reserve(drivers::VelodynePacketDecoder::kMaxPointsPerPacket);
  std::uint64_t data_packets = 0, rejected = 0, position_packets = 0, other_datagrams = 0, point_count = 0;
  std::uint64_t zero_range = 0;
  std::map<std::uint8_t, std::uint64_t> return_modes, products;
  std::string first_rejection;
  bool have_clock_spread = false;
  std::int64_t min_clock_diff_ns = 0, max_clock_diff_ns = 0;
  const drivers::SweepAssembler::SweepCallback ignore_sweep = [](const PointCloud&, const drivers::SweepStats&) {};

  const Result<void> read = (*reader)->for_each([&](const drivers::UdpDatagram& d) {
    if (d.dst_port == kPositionPort && d.payload.size() == 512) {
      ++position_packets;
      return;
    }
    if (d.dst_port != kDataPort && d.payload.size() != kDataPacketBytes) {
      ++other_datagrams;
      return;
    }
    ++data_packets;
    points.clear();
    const Result<drivers::VelodynePacketInfo> info =
        decoder.decode(d.payload, drivers::VelodyneReturnSelection::kAll, points);
    if (!info) {
      if (rejected++ == 0) first_rejection = fmt::format("data packet {}: {}", data_packets, info.error().message);
      return;
    }
    ++return_modes[info->return_mode];
    ++products[info->product_id];
    zero_range += info->points_zero_range;
    const Time packet_time = drivers::velodyne_time_from_top_of_hour(info->timestamp_us_past_hour, d.capture_time);
    const std::int64_t diff = (packet_time - d.capture_time).ns();
    if (!have_clock_spread) {
      min_clock_diff_ns = max_clock_diff_ns = diff;
      have_clock_spread = true;
    }
    min_clock_diff_ns = std::min(min_clock_diff_ns, diff);
    max_clock_diff_ns = std::max(max_clock_diff_ns, diff);
    for (const drivers::VelodynePoint& p : points) {
      fmt::format_to(std::back_inserter(csv.buffer), "{},{},{},{},{},{},{},{}\n", p.x, p.y, p.z, p.intensity, p.ring,
                     p.azimuth_deg, p.distance_m, seconds_text(packet_time.ns() + p.time_offset_ns));
    }
    point_count += points.size();
    assembler.add_packet(packet_time, points, ignore_sweep);
    csv.flush_if_large();
  });
  const bool written = csv.flush() && std::fflush(csv.file.get()) == 0;
  csv.file.reset();

  fmt::print("decoded {} as {} ({} calibration)\n", a.input.string(), drivers::to_string(model),
             a.calibration ? a.calibration->string() : std::string("built-in"));
  fmt::print("  data packets: {} ({} rejected)\n", data_packets, rejected);
  fmt::print("  position packets: {}, other datagrams skipped: {}\n", position_packets, other_datagrams);
  fmt::print("  points: {} written to {} ({} firing slots without return)\n", point_count, a.csv->string(),
             zero_range);
  fmt::print("  rotations: {} complete (cut at azimuth 0), {} points in the last partial one\n",
             assembler.sweeps_emitted(), assembler.pending_points());
  for (const auto& [byte, count] : return_modes) {
    fmt::print("  return mode byte 0x{:02X} ({}): {} packets\n", byte, return_mode_name(byte), count);
  }
  for (const auto& [byte, count] : products) {
    fmt::print("  product id byte 0x{:02X} ({}): {} packets\n", byte, product_name(byte), count);
  }
  if (have_clock_spread) {
    fmt::print("  sensor clock - capture clock: {:.6f} .. {:.6f} s\n", static_cast<double>(min_clock_diff_ns) * 1e-9,
               static_cast<double>(max_clock_diff_ns) * 1e-9);
  }
  if (!read) {
    fmt::print(stderr, "cairn decode: {} (packets before it were decoded)\n", read.error().message);
    return 1;
  }
  if (!written) {
    fmt::print(stderr, "cairn decode: writing {} failed\n", a.csv->string());
    return 1;
  }
  if (rejected > 0) {
    fmt::print(stderr, "cairn decode: {} data packets rejected; first: {}\n", rejected, first_rejection);
    return 1;
  }
  if (data_packets == 0) {
    fmt::print(stderr, "cairn decode: {} holds no Velodyne data packet (port {} or {} bytes)\n", a.input.string(),
               kDataPort, kDataPacketBytes);
    return 1;
  }
  return 0;
}

}  // namespace cairn::cli
