#include "cairn/mapping/slam2d/slam_2d_state_file.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <tuple>
#include <utility>

#include "cairn/core/crc32.h"

namespace cairn::mapping {
namespace {

constexpr std::string_view kMagic = "CAIRNS2D";
constexpr std::size_t kHeaderSize = 8 + 4 + 8 + 4;
constexpr std::uint64_t kNone = ~std::uint64_t{0};  // encodes an empty optional index

class Writer {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(static_cast<std::byte>(v)); }
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void u64(std::uint64_t v) {
    for (int k = 0; k < 8; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void size(std::size_t v) { u64(v); }
  void index(const std::optional<std::size_t>& v) { u64(v ? *v : kNone); }
  void pose(const Rigid2d& T) {
    f64(T.translation().x());
    f64(T.translation().y());
    f64(T.angle_rad());
  }
  void box(const Eigen::AlignedBox2i& b) {
    i32(b.min().x());
    i32(b.min().y());
    i32(b.max().x());
    i32(b.max().y());
  }
  std::vector<std::byte>& bytes() { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
};

// Reads fields in order; the first failure records "<file>: <what> at offset N (field F)" and every
// later read returns zeros, so parsing code stays linear and checks ok() at the end and before loops.
class Reader {
 public:
  Reader(std::span<const std::byte> data, std::size_t base_offset, std::string file)
      : data_(data), base_(base_offset), file_(std::move(file)) {}

  bool ok() const { return !failed_; }
  const std::string& error() const { return error_; }
  std::size_t offset() const { return base_ + pos_; }
  bool at_end() const { return pos_ == data_.size(); }
  void fail(std::string_view what, std::string_view field) {
    if (failed_) return;
    failed_ = true;
    error_ = file_ + ": " + std::string(what) + " at offset " + std::to_string(offset()) + " (field " +
             std::string(field) + ")";
  }

  std::uint64_t raw(std::size_t n, std::string_view field) {
    if (failed_) return 0;
    if (data_.size() - pos_ < n) {
      fail("truncated", field);
      return 0;
    }
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < n; ++k) v |= static_cast<std::uint64_t>(data_[pos_ + k]) << (8 * k);
    pos_ += n;
    return v;
  }
  std::uint8_t u8(std::string_view f) { return static_cast<std::uint8_t>(raw(1, f)); }
  std::uint32_t u32(std::string_view f) { return static_cast<std::uint32_t>(raw(4, f)); }
  std::uint64_t u64(std::string_view f) { return raw(8, f); }
  std::int32_t i32(std::string_view f) { return static_cast<std::int32_t>(u32(f)); }
  std::int64_t i64(std::string_view f) { return static_cast<std::int64_t>(u64(f)); }
  float f32(std::string_view f) { return std::bit_cast<float>(u32(f)); }
  double f64(std::string_view f) { return std::bit_cast<double>(u64(f)); }
  bool flag(std::string_view f) {
    const std::uint8_t v = u8(f);
    if (v > 1) fail("bad boolean", f);
    return v == 1;
  }
  std::size_t size(std::string_view f) { return static_cast<std::size_t>(u64(f)); }
  // An element count, checked against the bytes left (each element needs at least min_bytes), so a
  // corrupted count can never make us allocate more than the file holds.
  std::size_t count(std::string_view f, std::size_t min_bytes) {
    const std::uint64_t n = u64(f);
    if (failed_) return 0;
    if (n > (data_.size() - pos_) / std::max<std::size_t>(min_bytes, 1)) {
      fail("count larger than the remaining file", f);
      return 0;
    }
    return static_cast<std::size_t>(n);
  }
  std::optional<std::size_t> index(std::string_view f) {
    const std::uint64_t v = u64(f);
    if (v == kNone) return std::nullopt;
    return static_cast<std::size_t>(v);
  }
  Rigid2d pose(std::string_view f) {
    const double x = f64(f);
    const double y = f64(f);
    const double theta = f64(f);
    return Rigid2d({x, y}, theta);
  }
  Eigen::AlignedBox2i box(std::string_view f) {
    Eigen::AlignedBox2i b;
    b.min().x() = i32(f);
    b.min().y() = i32(f);
    b.max().x() = i32(f);
    b.max().y() = i32(f);
    return b;
  }

 private:
  std::span<const std::byte> data_;
  std::size_t base_;
  std::string file_;
  std::size_t pos_ = 0;
  bool failed_ = false;
  std::string error_;
};

constexpr std::size_t kCellsPerBlock = TsdfGrid2d::kBlockEdgeCells * TsdfGrid2d::kBlockEdgeCells;

void write_blocks(Writer& w, const std::vector<TsdfBlockState2d>& blocks) {
  w.size(blocks.size());
  for (const TsdfBlockState2d& b : blocks) {
    w.i32(b.index.x());
    w.i32(b.index.y());
    for (const TsdfCell2d& c : b.cells) {
      w.f32(c.sdf_m);
      w.f32(c.weight);
    }
  }
}

std::vector<TsdfBlockState2d> read_blocks(Reader& r, std::string_view field) {
  std::vector<TsdfBlockState2d> blocks(r.count(field, 8 + kCellsPerBlock * 8));
  for (TsdfBlockState2d& b : blocks) {
    b.index.x() = r.i32(field);
    b.index.y() = r.i32(field);
    for (TsdfCell2d& c : b.cells) {
      c.sdf_m = r.f32(field);
      c.weight = r.f32(field);
    }
  }
  return blocks;
}

void write_optional_pose(Writer& w, const std::optional<Rigid2d>& T) {
  w.u8(T ? 1 : 0);
  w.pose(T.value_or(Rigid2d()));
}

std::optional<Rigid2d> read_optional_pose(Reader& r, std::string_view field) {
  const bool present = r.flag(field);
  const Rigid2d T = r.pose(field);
  if (!present) return std::nullopt;
  return T;
}

std::vector<std::byte> encode(const Slam2dState& s) {
  Writer w;
  w.f64(s.fine_resolution_m);
  w.f64(s.coarse_resolution_m);
  w.f64(s.truncation_cells);
  w.size(s.insertions_per_submap);

  w.size(s.local.active_submaps.size());
  for (const std::size_t a : s.local.active_submaps) w.size(a);
  write_optional_pose(w, s.local.last_odometry);
  w.pose(s.local.last_T_local_sensor);
  write_optional_pose(w, s.local.last_inserted_pose);
  w.i64(s.local.last_inserted_stamp.ns());
  w.size(s.local.scans);
  w.size(s.local.matched_scans);

  w.size(s.submaps.size());
  for (const SubmapState2d& m : s.submaps) {
    w.pose(m.T_local_submap);
    w.size(m.insertions);
    w.box(m.fine_bounds);
    w.box(m.coarse_bounds);
    write_blocks(w, m.fine_blocks);
    write_blocks(w, m.coarse_blocks);
  }

  w.size(s.scans.size());
  for (const Slam2dState::Scan& scan : s.scans) {
    w.i64(scan.stamp.ns());
    w.pose(scan.T_local_sensor);
    w.pose(scan.odometry);
    w.index(scan.node_scan);
    w.index(scan.anchor);
    w.pose(scan.T_anchor_scan);
  }
  w.size(s.node_scans.size());
  for (const Slam2dState::NodeScan& n : s.node_scans) {
    w.size(n.graph_node);
    w.size(n.scan);
    w.pose(n.T_local_sensor);
    w.size(n.points.size());
    for (const Eigen::Vector2d& p : n.points) {
      w.f64(p.x());
      w.f64(p.y());
    }
  }
  w.size(s.submap_records.size());
  for (const Slam2dState::SubmapRecord& m : s.submap_records) {
    w.size(m.graph_node);
    w.u8(m.finished ? 1 : 0);
    w.size(m.node_scans.size());
    for (const std::size_t n : m.node_scans) w.size(n);
  }
  w.size(s.graph_nodes.size());
  for (const Slam2dState::GraphNode& n : s.graph_nodes) {
    w.u8(n.kind == PoseGraphNodeKind2d::kSubmap ? 1 : 0);
    for (int k = 0; k < 3; ++k) w.f64(n.x_y_theta[k]);
    w.u8(n.fixed ? 1 : 0);
  }
  w.size(s.constraints.size());
  for (const PoseGraphConstraint2d& c : s.constraints) {
    w.size(c.from_node);
    w.size(c.to_node);
    w.pose(c.T_from_to);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) w.f64(c.information(i, j));
    }
    w.u8(static_cast<std::uint8_t>(c.kind));
  }
  w.size(s.pending_matches.size());
  for (const Slam2dState::Match& m : s.pending_matches) {
    w.size(m.submap);
    w.size(m.node_scan);
    w.pose(m.T_submap_sensor);
  }
  w.pose(s.T_global_local);
  w.size(s.newest_closure_node.size());
  for (const std::optional<std::size_t>& n : s.newest_closure_node) w.index(n);
  w.size(s.pending_closures);
  w.size(s.nodes_at_last_optimization);
  w.size(s.finished_submaps);
  w.size(s.loop_closures);
  w.size(s.optimizations);
  w.size(s.search_jobs);
  w.size(s.connected_search_jobs);
  return std::move(w.bytes());
}

Slam2dState decode(Reader& r) {
  Slam2dState s;
  s.fine_resolution_m = r.f64("fine_resolution_m");
  s.coarse_resolution_m = r.f64("coarse_resolution_m");
  s.truncation_cells = r.f64("truncation_cells");
  s.insertions_per_submap = r.size("insertions_per_submap");

  s.local.active_submaps.resize(r.count("local.active_submaps", 8));
  for (std::size_t& a : s.local.active_submaps) a = r.size("local.active_submaps");
  s.local.last_odometry = read_optional_pose(r, "local.last_odometry");
  s.local.last_T_local_sensor = r.pose("local.last_T_local_sensor");
  s.local.last_inserted_pose = read_optional_pose(r, "local.last_inserted_pose");
  s.local.last_inserted_stamp = Time::from_ns(r.i64("local.last_inserted_stamp"));
  s.local.scans = r.size("local.scans");
  s.local.matched_scans = r.size("local.matched_scans");

  s.submaps.resize(r.count("submaps", 24 + 8 + 32 + 16));
  for (SubmapState2d& m : s.submaps) {
    m.T_local_submap = r.pose("submap.T_local_submap");
    m.insertions = r.size("submap.insertions");
    m.fine_bounds = r.box("submap.fine_bounds");
    m.coarse_bounds = r.box("submap.coarse_bounds");
    m.fine_blocks = read_blocks(r, "submap.fine_blocks");
    m.coarse_blocks = read_blocks(r, "submap.coarse_blocks");
  }

  s.scans.resize(r.count("scans", 8 + 24 * 4 + 16));
  for (Slam2dState::Scan& scan : s.scans) {
    scan.stamp = Time::from_ns(r.i64("scan.stamp"));
    scan.T_local_sensor = r.pose("scan.T_local_sensor");
    scan.odometry = r.pose("scan.odometry");
    scan.node_scan = r.index("scan.node_scan");
    scan.anchor = r.index("scan.anchor");
    scan.T_anchor_scan = r.pose("scan.T_anchor_scan");
  }
  s.node_scans.resize(r.count("node_scans", 16 + 24 + 8));
  for (Slam2dState::NodeScan& n : s.node_scans) {
    n.graph_node = r.size("node_scan.graph_node");
    n.scan = r.size("node_scan.scan");
    n.T_local_sensor = r.pose("node_scan.T_local_sensor");
    n.points.resize(r.count("node_scan.points", 16));
    for (Eigen::Vector2d& p : n.points) {
      p.x() = r.f64("node_scan.points");
      p.y() = r.f64("node_scan.points");
    }
  }
  s.submap_records.resize(r.count("submap_records", 8 + 1 + 8));
  for (Slam2dState::SubmapRecord& m : s.submap_records) {
    m.graph_node = r.size("submap_record.graph_node");
    m.finished = r.flag("submap_record.finished");
    m.node_scans.resize(r.count("submap_record.node_scans", 8));
    for (std::size_t& n : m.node_scans) n = r.size("submap_record.node_scans");
  }
  s.graph_nodes.resize(r.count("graph_nodes", 1 + 24 + 1));
  for (Slam2dState::GraphNode& n : s.graph_nodes) {
    n.kind = r.flag("graph_node.kind") ? PoseGraphNodeKind2d::kSubmap : PoseGraphNodeKind2d::kScan;
    for (int k = 0; k < 3; ++k) n.x_y_theta[k] = r.f64("graph_node.pose");
    n.fixed = r.flag("graph_node.fixed");
  }
  s.constraints.resize(r.count("constraints", 16 + 24 + 72 + 1));
  for (PoseGraphConstraint2d& c : s.constraints) {
    c.from_node = r.size("constraint.from_node");
    c.to_node = r.size("constraint.to_node");
    c.T_from_to = r.pose("constraint.T_from_to");
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) c.information(i, j) = r.f64("constraint.information");
    }
    const std::uint8_t kind = r.u8("constraint.kind");
    if (kind > static_cast<std::uint8_t>(PoseGraphConstraintKind2d::kLoopClosure)) r.fail("bad value", "constraint.kind");
    c.kind = static_cast<PoseGraphConstraintKind2d>(kind);
  }
  s.pending_matches.resize(r.count("pending_matches", 16 + 24));
  for (Slam2dState::Match& m : s.pending_matches) {
    m.submap = r.size("pending_match.submap");
    m.node_scan = r.size("pending_match.node_scan");
    m.T_submap_sensor = r.pose("pending_match.T_submap_sensor");
  }
  s.T_global_local = r.pose("T_global_local");
  s.newest_closure_node.resize(r.count("newest_closure_node", 8));
  for (std::optional<std::size_t>& n : s.newest_closure_node) n = r.index("newest_closure_node");
  s.pending_closures = r.size("pending_closures");
  s.nodes_at_last_optimization = r.size("nodes_at_last_optimization");
  s.finished_submaps = r.size("finished_submaps");
  s.loop_closures = r.size("loop_closures");
  s.optimizations = r.size("optimizations");
  s.search_jobs = r.size("search_jobs");
  s.connected_search_jobs = r.size("connected_search_jobs");
  if (r.ok() && !r.at_end()) r.fail("trailing bytes after the payload", "end");
  return s;
}

}  // namespace

std::vector<TsdfBlockState2d> export_tsdf_blocks(const TsdfGrid2d& grid) {
  std::vector<TsdfBlockState2d> blocks;
  blocks.reserve(grid.block_count());
  grid.for_each_block([&](const Eigen::Vector2i& index, const TsdfCell2d* cells) {
    TsdfBlockState2d b;
    b.index = index;
    std::copy(cells, cells + kCellsPerBlock, b.cells.begin());
    blocks.push_back(b);
  });
  std::sort(blocks.begin(), blocks.end(), [](const TsdfBlockState2d& a, const TsdfBlockState2d& b) {
    return std::tie(a.index.x(), a.index.y()) < std::tie(b.index.x(), b.index.y());
  });
  return blocks;
}

void import_tsdf_blocks(const std::vector<TsdfBlockState2d>& blocks, TsdfGrid2d& grid) {
  for (const TsdfBlockState2d& b : blocks) std::copy(b.cells.begin(), b.cells.end(), grid.block_cells(b.index));
}

Result<void> save_slam2d_state(const Slam2dState& state, const std::filesystem::path& path) {
  const std::vector<std::byte> payload = encode(state);
  Writer header;
  for (const char c : kMagic) header.u8(static_cast<std::uint8_t>(c));
  header.u32(kSlam2dStateFormatVersion);
  header.u64(payload.size());
  header.u32(crc32_ieee(payload));
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Error{path.string() + ": cannot open " + tmp.string() + " for writing"};
    out.write(reinterpret_cast<const char*>(header.bytes().data()), static_cast<std::streamsize>(header.bytes().size()));
    out.write(reinterpret_cast<const char*>(payload.data()), static_cast<std::streamsize>(payload.size()));
    out.flush();
    if (!out) return Error{path.string() + ": write to " + tmp.string() + " failed"};
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return Error{path.string() + ": rename from " + tmp.string() + " failed: " + ec.message()};
  return {};
}

Result<Slam2dState> load_slam2d_state(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path.string() + ": cannot open for reading"};
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Error{path.string() + ": read failed"};
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(raw.data()), raw.size());
  Reader header(bytes.first(std::min(bytes.size(), kHeaderSize)), 0, path.string());
  std::string magic;
  for (std::size_t k = 0; k < kMagic.size(); ++k) magic.push_back(static_cast<char>(header.u8("magic")));
  if (!header.ok()) return Error{header.error()};
  if (magic != kMagic) return Error{path.string() + ": not a cairn 2D SLAM state file (bad magic at offset 0)"};
  const std::uint32_t version = header.u32("format_version");
  if (header.ok() && version != kSlam2dStateFormatVersion) {
    return Error{path.string() + ": format version " + std::to_string(version) + " at offset 8, this build reads " +
                 std::to_string(kSlam2dStateFormatVersion)};
  }
  const std::uint64_t payload_size = header.u64("payload_size");
  const std::uint32_t crc = header.u32("payload_crc32");
  if (!header.ok()) return Error{header.error()};
  if (bytes.size() - kHeaderSize != payload_size) {
    return Error{path.string() + ": payload size " + std::to_string(payload_size) + " (offset 12) but the file holds " +
                 std::to_string(bytes.size() - kHeaderSize) + " bytes after the header (truncated or extended)"};
  }
  const std::span<const std::byte> payload = bytes.subspan(kHeaderSize);
  if (crc32_ieee(payload) != crc) {
    return Error{path.string() + ": CRC-32 mismatch over the payload (offsets " + std::to_string(kHeaderSize) + ".." +
                 std::to_string(bytes.size()) + "): the file is corrupted"};
  }
  Reader reader(payload, kHeaderSize, path.string());
  Slam2dState state = decode(reader);
  if (!reader.ok()) return Error{reader.error()};
  return state;
}

}  // namespace cairn::mapping
