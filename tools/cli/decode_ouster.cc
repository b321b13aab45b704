// `cairn decode --sensor ouster INPUT.pcap --metadata M.json (--csv OUT | --ouster-digest)`.
//
// Lidar packets: UDP datagrams to the metadata's udp_port_lidar (default 7502); IMU packets to
// udp_port_imu (7503) are counted and decoded (reported in the summary), nothing else is read.
//
// --csv: one row per return with range > 0 (both returns for dual-return profiles), columns
//   x,y,z (m, Ouster sensor frame = ROS axes: x forward, y left, z up; SDK formula, ouster_xyz.h),
//   intensity (REFLECTIVITY of that return), ring (0 = lowest beam, i.e. H − 1 − row),
//   azimuth_deg (direction of the point, clockwise from x forward, [0, 360) — as the Velodyne
//   decoder writes it), distance_m (measured range), time_s (the column timestamp of the sensor
//   clock, seconds, printed from integer ns). Rows are in frame order, columns by measurement id.
// --ouster-digest: prints the ouster-sdk digest JSON (packet_hash + scans; ouster_digest.h) on stdout;
//   the summary goes to stderr so that stdout is exactly the JSON.
//
// Exit status: 0 when every lidar packet decoded, 1 when the input or metadata cannot be read, a
// packet was rejected or the output could not be written, 2 for options this decoder has no use for.

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <iterator>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cairn/drivers/ouster/ouster_capture.h"
#include "cairn/drivers/ouster/ouster_digest.h"
#include "cairn/drivers/ouster/ouster_imu_packet.h"
#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/drivers/ouster/ouster_scan_batcher.h"
#include "cairn/drivers/ouster/ouster_xyz.h"
#include "decode_command.h"

namespace cairn::cli {
namespace {

using drivers::OusterField;

std::string seconds_text(std::uint64_t ns) { return fmt::format("{}.{:09d}", ns / 1'000'000'000ULL, ns % 1'000'000'000ULL); }

struct CsvWriter {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file{nullptr, &std::fclose};
  std::string buffer;
  bool ok = true;
  void flush() {
    if (!buffer.empty() && std::fwrite(buffer.data(), 1, buffer.size(), file.get()) != buffer.size()) ok = false;
    buffer.clear();
  }
};

struct Totals {
  std::uint64_t scans = 0, complete_scans = 0, points = 0;
};

void write_scan(const drivers::OusterLidarScan& scan, const drivers::OusterXyzLut& lut, CsvWriter& csv, Totals& totals) {
  struct Return {
    const std::vector<std::uint32_t>* range;
    const std::vector<std::uint32_t>* reflectivity;
  };
  std::vector<Return> returns;
  if (const auto* r = scan.field(OusterField::kRange)) returns.push_back({r, scan.field(OusterField::kReflectivity)});
  if (const auto* r = scan.field(OusterField::kRange2)) returns.push_back({r, scan.field(OusterField::kReflectivity2)});
  const auto w = static_cast<std::size_t>(scan.width);
  for (int m = 0; m < scan.width; ++m) {
    if ((scan.status[static_cast<std::size_t>(m)] & 1U) == 0) continue;
    const std::string time = seconds_text(scan.timestamp_ns[static_cast<std::size_t>(m)]);
    for (int row = 0; row < scan.height; ++row) {
      const std::size_t i = static_cast<std::size_t>(row) * w + static_cast<std::size_t>(m);
      for (const Return& ret : returns) {
        const std::uint32_t range = (*ret.range)[i];
        if (range == 0) continue;
        const auto p = lut.point(row, m, range);
        double az = -std::atan2(static_cast<double>(p[1]), static_cast<double>(p[0])) * 180.0 / std::numbers::pi;
        if (az < 0) az += 360.0;
        if (az >= 360.0) az -= 360.0;
        const std::uint32_t intensity = ret.reflectivity != nullptr ? (*ret.reflectivity)[i] : 0;
        fmt::format_to(std::back_inserter(csv.buffer), "{},{},{},{},{},{},{},{}\n", p[0], p[1], p[2], intensity,
                       scan.height - 1 - row, static_cast<float>(az), static_cast<float>(range) * 1e-3F, time);
        ++totals.points;
      }
    }
    if (csv.buffer.size() > (1U << 20)) csv.flush();
  }
}

}  // namespace

int decode_ouster(const DecodeArguments& a) {
  if (a.json || a.calibration) {
    fmt::print(stderr, "cairn decode: --sensor ouster takes --metadata and --csv or --ouster-digest (no {})\n",
               a.json ? "--json" : "--calibration");
    return 2;
  }
  if (!a.metadata) {
    fmt::print(stderr, "cairn decode: --sensor ouster needs --metadata JSON\n");
    return 2;
  }
  if (a.csv.has_value() == a.ouster_digest) {
    fmt::print(stderr, "cairn decode: --sensor ouster needs exactly one of --csv OUT or --ouster-digest\n");
    return 2;
  }
  drivers::OusterMetadata md;
  try {
    md = drivers::load_ouster_metadata(*a.metadata);
  } catch (const std::exception& e) {
    fmt::print(stderr, "cairn decode: {}\n", e.what());
    return 1;
  }
  auto format = drivers::OusterPacketFormat::from_metadata(md);
  if (!format) {
    fmt::print(stderr, "cairn decode: {}: {}\n", a.metadata->string(), format.error().message);
    return 1;
  }
  auto capture = drivers::read_ouster_capture(a.input.string(), md.udp_port_lidar, md.udp_port_imu);
  if (!capture) {
    fmt::print(stderr, "cairn decode: {}: {}\n", a.input.string(), capture.error().message);
    return 1;
  }

  std::uint64_t imu_samples = 0, imu_rejected = 0;
  for (const auto& p : capture->imu_packets) {
    if (md.udp_profile_imu == drivers::OusterImuProfile::kAccel32Gyro32Nmea) {
      auto r = drivers::decode_ouster_nmea_imu_packet(p);
      if (r) imu_samples += r->measurements.size(); else ++imu_rejected;
    } else {
      auto r = drivers::decode_ouster_legacy_imu_packet(p);
      if (r) ++imu_samples; else ++imu_rejected;
    }
  }

  std::FILE* summary = a.ouster_digest ? stderr : stdout;
  std::uint64_t rejected = 0;
  std::string first_rejection;
  Totals totals;
  bool written = true;

  if (a.ouster_digest) {
    std::size_t bad = 0;
    auto digest = drivers::ouster_stream_digest(md, capture->lidar_packets, &bad);
    if (!digest) {
      fmt::print(stderr, "cairn decode: {}\n", digest.error().message);
      return 1;
    }
    rejected = bad;
    if (rejected > 0) first_rejection = "see packet sizes (expected " + std::to_string(format->packet_size()) + " bytes)";
    totals.scans = digest->scans.size();
    fmt::print("{}\n", drivers::to_json(*digest));
    written = std::fflush(stdout) == 0;
  } else {
    CsvWriter csv;
    csv.file.reset(std::fopen(a.csv->c_str(), "wb"));
    if (!csv.file) {
      fmt::print(stderr, "cairn decode: cannot write {}\n", a.csv->string());
      return 1;
    }
    csv.buffer = "x,y,z,intensity,ring,azimuth_deg,distance_m,time_s\n";
    const drivers::OusterXyzLut lut(md);
    drivers::OusterScanBatcher batcher(*format, md.columns_per_frame);
    const auto on_scan = [&](const drivers::OusterLidarScan& scan) {
      ++totals.scans;
      if (scan.complete(md.column_window[0], md.column_window[1])) ++totals.complete_scans;
      write_scan(scan, lut, csv, totals);
    };
    for (std::size_t i = 0; i < capture->lidar_packets.size(); ++i) {
      auto r = batcher.add_packet(capture->lidar_packets[i]);
      if (!r) {
        if (rejected++ == 0) first_rejection = fmt::format("lidar packet {}: {}", i + 1, r.error().message);
        continue;
      }
      if (r->has_value()) on_scan(**r);
    }
    if (auto last = batcher.flush()) on_scan(*last);
    csv.flush();
    written = csv.ok && std::fflush(csv.file.get()) == 0;
    csv.file.reset();
    const auto& st = batcher.stats();
    fmt::print(summary, "  points: {} written to {}\n", totals.points, a.csv->string());
    fmt::print(summary, "  columns skipped: {} invalid status, {} measurement id >= W; reordered packets dropped: {}\n",
               st.columns_invalid, st.columns_out_of_range, st.packets_reordered_dropped);
  }

  fmt::print(summary, "decoded {} as Ouster {} {} ({}, {} x {}, {} fps)\n", a.input.string(), md.prod_line, md.build_rev,
             md.udp_profile_lidar_name, md.pixels_per_column, md.columns_per_frame, md.mode_fps);
  fmt::print(summary, "  lidar packets: {} ({} rejected), frames: {}", capture->lidar_packets.size(), rejected, totals.scans);
  if (!a.ouster_digest) fmt::print(summary, " ({} complete)", totals.complete_scans);
  fmt::print(summary, "\n  imu packets: {} ({} samples, {} rejected), other datagrams: {}\n", capture->imu_packets.size(),
             imu_samples, imu_rejected, capture->other_datagrams);
  if (!written) {
    fmt::print(stderr, "cairn decode: writing the output failed\n");
    return 1;
  }
  if (rejected > 0) {
    fmt::print(stderr, "cairn decode: {} lidar packets rejected; first: {}\n", rejected, first_rejection);
    return 1;
  }
  if (capture->lidar_packets.empty()) {
    fmt::print(stderr, "cairn decode: {} holds no lidar packet on port {}\n", a.input.string(), md.udp_port_lidar);
    return 1;
  }
  return 0;
}

}  // namespace cairn::cli
