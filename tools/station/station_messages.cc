#include "station_messages.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "cairn/core/crc32.h"
#include "cairn/daemon/png_encoder.h"
#include "cairn/mapping/point_cloud_ply.h"

namespace cairn::station {
namespace {

std::string str(const char* s) { return s != nullptr ? s : ""; }

template <typename Seq>
auto span_of(const Seq& s) {
  return std::span(s._buffer, s._length);
}

std::optional<std::uint32_t> float_field_offset(const sensor_msgs_msg_dds__PointCloud2_& m, const char* name) {
  for (const auto& f : span_of(m.fields)) {
    if (str(f.name) == name && f.datatype == 7 && f.count == 1) return f.offset;
  }
  return std::nullopt;
}

float read_f32(const std::uint8_t* p) {
  float v = 0;
  std::memcpy(&v, p, 4);
  return v;
}

}  // namespace

nlohmann::json to_json(const sensor_msgs_msg_dds__PointCloud2_& m) {
  nlohmann::json fields = nlohmann::json::array();
  for (const auto& f : span_of(m.fields)) {
    fields.push_back({{"name", str(f.name)}, {"offset", f.offset}, {"datatype", f.datatype}, {"count", f.count}});
  }
  const auto data = span_of(m.data);
  return {{"stamp_sec", m.header.stamp.sec}, {"stamp_nanosec", m.header.stamp.nanosec},
          {"frame_id", str(m.header.frame_id)}, {"height", m.height}, {"width", m.width},
          {"fields", std::move(fields)}, {"is_bigendian", m.is_bigendian}, {"point_step", m.point_step},
          {"row_step", m.row_step}, {"data_bytes", data.size()}, {"data_crc32", crc32_ieee(std::as_bytes(data))},
          {"is_dense", m.is_dense}};
}

nlohmann::json to_json(const tf2_msgs_msg_dds__TFMessage_& m) {
  nlohmann::json transforms = nlohmann::json::array();
  for (const auto& t : span_of(m.transforms)) {
    const auto& tr = t.transform.translation;
    const auto& q = t.transform.rotation;
    transforms.push_back({{"parent", str(t.header.frame_id)}, {"child", str(t.child_frame_id)},
                          {"translation", {tr.x, tr.y, tr.z}}, {"rotation_xyzw", {q.x, q.y, q.z, q.w}}});
  }
  return {{"transforms", std::move(transforms)}};
}

nlohmann::json to_json(const cairn_msgs_msg_dds__Status_& m) {
  nlohmann::json sources = nlohmann::json::array();
  for (const auto& s : span_of(m.sources)) {
    sources.push_back({{"name", str(s.name)}, {"alive", s.alive}, {"monitored", s.monitored}, {"rate_hz", s.rate_hz},
                       {"packets", s.packets}});
  }
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : span_of(m.stages)) {
    stages.push_back({{"name", str(s.name)}, {"alive", s.alive}, {"processed", s.processed}});
  }
  nlohmann::json queues = nlohmann::json::array();
  for (const auto& q : span_of(m.queues)) {
    queues.push_back({{"name", str(q.name)}, {"depth", q.depth}, {"dropped", q.dropped}});
  }
  return {{"profile", str(m.profile)}, {"state", m.state},     {"mode", str(m.mode)},   {"paused", m.paused},
          {"uptime_s", m.uptime_s},    {"sources", sources},   {"stages", stages},      {"queues", queues},
          {"cpu_percent", m.cpu_percent}, {"rss_bytes", m.rss_bytes}, {"sweeps_published", m.sweeps_published},
          {"commands_received", m.commands_received}};
}

nlohmann::json to_json(const cairn_msgs_msg_dds__CommandAck_& m) {
  return {{"command_id", m.command_id}, {"kind", m.kind}, {"result", m.result}, {"reason", str(m.reason)},
          {"mode", str(m.mode)}, {"paused", m.paused}};
}

nlohmann::json to_json(const nav_msgs_msg_dds__Odometry_& m) {
  const auto& p = m.pose.pose.position;
  const auto& q = m.pose.pose.orientation;
  const auto& v = m.twist.twist.linear;
  const auto& w = m.twist.twist.angular;
  return {{"stamp_sec", m.header.stamp.sec}, {"stamp_nanosec", m.header.stamp.nanosec},
          {"frame_id", str(m.header.frame_id)}, {"child_frame_id", str(m.child_frame_id)},
          {"position", {p.x, p.y, p.z}}, {"orientation_xyzw", {q.x, q.y, q.z, q.w}},
          {"linear", {v.x, v.y, v.z}}, {"angular", {w.x, w.y, w.z}}};
}

nlohmann::json to_json(const sensor_msgs_msg_dds__Imu_& m) {
  const auto& q = m.orientation;
  const auto& w = m.angular_velocity;
  const auto& a = m.linear_acceleration;
  return {{"stamp_sec", m.header.stamp.sec}, {"stamp_nanosec", m.header.stamp.nanosec},
          {"frame_id", str(m.header.frame_id)}, {"orientation_xyzw", {q.x, q.y, q.z, q.w}},
          {"angular_velocity", {w.x, w.y, w.z}}, {"linear_acceleration", {a.x, a.y, a.z}}};
}

nlohmann::json to_json(const sensor_msgs_msg_dds__CompressedImage_& m) {
  const auto data = span_of(m.data);
  return {{"stamp_sec", m.header.stamp.sec}, {"stamp_nanosec", m.header.stamp.nanosec},
          {"frame_id", str(m.header.frame_id)}, {"format", str(m.format)}, {"data_bytes", data.size()},
          {"data_crc32", crc32_ieee(std::as_bytes(data))}};
}

std::string status_screen(const cairn_msgs_msg_dds__Status_& m) {
  static const char* const kStates[] = {"OK", "DEGRADED", "STALLED"};
  std::string out = fmt::format("cairnd {} — {}  mode {}{}  up {:.0f} s  cpu {:.0f}%  rss {:.0f} MB  sweeps {}\n",
                                str(m.profile), m.state < 3 ? kStates[m.state] : "?", str(m.mode),
                                m.paused ? " (PAUSED)" : "", m.uptime_s, m.cpu_percent,
                                static_cast<double>(m.rss_bytes) / 1e6, m.sweeps_published);
  for (const auto& s : span_of(m.sources)) {
    out += fmt::format("  source {:<12} {:<5} {:>9.1f} Hz  silent {:>6.2f} s  {:>10} packets  {} errors\n", str(s.name),
                       !s.monitored ? "-" : (s.alive ? "alive" : "DEAD"), s.rate_hz, s.silence_s, s.packets,
                       s.receive_errors);
  }
  for (const auto& t : span_of(m.stages)) {
    out += fmt::format("  thread {:<16} {:<7} {:>9} items  hand-over p99 {:>8.0f} us  processing p99 {:>8.0f} us\n",
                       str(t.name), t.alive ? "alive" : "STALLED", t.processed, t.handover_p99_us,
                       t.processing_p99_us);
  }
  for (const auto& q : span_of(m.queues)) {
    out += fmt::format("  queue  {:<22} {:>6}/{:<6} high {:>6}  dropped {}{}\n", str(q.name), q.depth, q.capacity,
                       q.high_water, q.dropped, q.full_alarm ? "  FULL" : "");
  }
  return out;
}

std::vector<mapping::VoxelPoint> cloud_points(const sensor_msgs_msg_dds__PointCloud2_& m) {
  const auto ox = float_field_offset(m, "x");
  const auto oy = float_field_offset(m, "y");
  const auto oz = float_field_offset(m, "z");
  const auto oi = float_field_offset(m, "intensity");
  if (!ox || !oy || !oz || m.is_bigendian) throw std::runtime_error("cloud has no little-endian float32 x, y, z");
  for (const auto& o : {ox, oy, oz, oi}) {
    if (o && *o + 4 > m.point_step) throw std::runtime_error("cloud field beyond point_step");
  }
  const std::size_t n = static_cast<std::size_t>(m.width) * m.height;
  if (m.point_step < 12 || static_cast<std::size_t>(m.point_step) * n > m.data._length) {
    throw std::runtime_error("cloud data shorter than width * height * point_step");
  }
  std::vector<mapping::VoxelPoint> points(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = m.data._buffer + i * m.point_step;
    points[i].position_in_map = {read_f32(p + *ox), read_f32(p + *oy), read_f32(p + *oz)};
    points[i].intensity = oi ? read_f32(p + *oi) : 0.0F;
    points[i].count = 1;
  }
  return points;
}

TopViewImage write_top_view_png(const std::vector<mapping::VoxelPoint>& points, const std::filesystem::path& path,
                                double resolution_m, std::uint32_t max_side_px) {
  if (!(resolution_m > 0.0) || max_side_px == 0) throw std::invalid_argument("top view: resolution and size must be > 0");
  TopViewImage v;
  Eigen::AlignedBox3d box;
  for (const mapping::VoxelPoint& p : points) {
    if (p.position_in_map.allFinite()) box.extend(p.position_in_map.cast<double>());
  }
  if (box.isEmpty()) throw std::runtime_error("top view: the cloud has no finite point");
  // Coarser cells rather than an unbounded image for a very large map.
  const double extent = std::max(box.sizes().x(), box.sizes().y());
  v.resolution_m = std::max(resolution_m, extent / static_cast<double>(max_side_px - 1));
  v.width = static_cast<std::uint32_t>(box.sizes().x() / v.resolution_m) + 1;
  v.height = static_cast<std::uint32_t>(box.sizes().y() / v.resolution_m) + 1;
  v.origin_xy = {box.min().x(), box.min().y()};
  // Highest point per cell, drawn dark (low) to light grey (high) on white; +y is up in the image.
  std::vector<float> top(static_cast<std::size_t>(v.width) * v.height, -std::numeric_limits<float>::infinity());
  for (const mapping::VoxelPoint& p : points) {
    if (!p.position_in_map.allFinite()) continue;
    const auto col = static_cast<std::uint32_t>((p.position_in_map.x() - box.min().x()) / v.resolution_m);
    const auto row = static_cast<std::uint32_t>((box.max().y() - p.position_in_map.y()) / v.resolution_m);
    float& t = top[static_cast<std::size_t>(std::min(row, v.height - 1)) * v.width + std::min(col, v.width - 1)];
    t = std::max(t, p.position_in_map.z());
  }
  const double z_span = std::max(box.sizes().z(), 1e-6);
  std::vector<std::uint8_t> gray(top.size(), 255);
  for (std::size_t i = 0; i < top.size(); ++i) {
    if (!std::isfinite(top[i])) continue;
    gray[i] = static_cast<std::uint8_t>(std::lround(200.0 * (top[i] - box.min().z()) / z_span));
    ++v.occupied_cells;
  }
  std::vector<std::uint8_t> scratch, png;
  if (Result<void> r = daemon::encode_png({v.width, v.height, daemon::PngColor::kGray8, gray}, 6, scratch, png); !r.ok()) {
    throw std::runtime_error("top view: " + r.error().message);
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
  return v;
}

mapping::OccupancySlice occupancy_slice(const nav_msgs_msg_dds__OccupancyGrid_& grid) {
  mapping::OccupancySlice s;
  const std::size_t cells = static_cast<std::size_t>(grid.info.width) * grid.info.height;
  if (cells == 0 || grid.data._length != cells) return s;
  s.resolution_m = grid.info.resolution;
  s.origin_m = Eigen::Vector2d(grid.info.origin.position.x, grid.info.origin.position.y);
  s.width = grid.info.width;
  s.height = grid.info.height;
  s.cells.resize(cells);
  for (std::size_t i = 0; i < cells; ++i) {
    const auto c = static_cast<std::int8_t>(grid.data._buffer[i]);
    s.cells[i] = c;
    if (c == mapping::OccupancySlice::kFree) ++s.free_cells;
    if (c >= mapping::OccupancySlice::kOccupiedThreshold) ++s.occupied_cells;
  }
  return s;
}

}  // namespace cairn::station
