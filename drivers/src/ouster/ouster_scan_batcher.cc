#include "cairn/drivers/ouster/ouster_scan_batcher.h"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>
#include <utility>

#include "ouster_le_bytes.h"

namespace cairn::drivers {
namespace {

// Fixed-width little-endian load; the constant width lets the compiler emit one load.
template <std::size_t N>
std::uint32_t load_le(const std::byte* p) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < N; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}

// One field of the accepted columns of a packet, row by row: out[row * W + m] for each column.
template <std::size_t N>
void extract(const std::byte* packet, const OusterPacketFormat& f, const OusterFieldLayout& l,
             std::span<const std::pair<int, std::size_t>> columns, std::uint32_t* out, std::size_t width) {
  const std::uint32_t mask = l.mask != 0 ? l.mask : 0xFFFFFFFFU;
  const int right = l.shift > 0 ? l.shift : 0;
  const int left = l.shift < 0 ? -l.shift : 0;
  for (int r = 0; r < f.pixels_per_column(); ++r) {
    std::uint32_t* row = out + static_cast<std::size_t>(r) * width;
    for (const auto& [c, m] : columns) {
      row[m] = ((load_le<N>(packet + f.pixel_offset(c, r) + l.offset) & mask) >> right) << left;
    }
  }
}

}  // namespace

OusterScanBatcher::OusterScanBatcher(OusterPacketFormat format, int columns_per_frame, std::vector<OusterField> fields)
    : format_(std::move(format)), width_(columns_per_frame), field_names_(std::move(fields)) {
  if (width_ < 1 || width_ > 65536) throw std::invalid_argument("ouster batcher: columns_per_frame must be 1..65536");
  if (field_names_.empty()) field_names_ = format_.default_scan_fields();
  for (const OusterField f : field_names_) {
    const OusterFieldLayout* l = format_.layout(f);
    if (l == nullptr) {
      throw std::invalid_argument(std::string("ouster batcher: profile ") + to_string(format_.profile()) +
                                  " has no field " + to_string(f));
    }
    layouts_.push_back(l);
  }
  if (format_.profile() == OusterLidarProfile::kFusaRng15Rfl8Nir8Dual) frame_id_mask_ = 0xFFFFFFFFU;
  scan_ = OusterLidarScan(width_, format_.pixels_per_column(), field_names_);
}

OusterLidarScan OusterScanBatcher::take_spare() {
  if (spare_) {
    OusterLidarScan s = std::move(*spare_);
    spare_.reset();
    return s;
  }
  return OusterLidarScan(width_, format_.pixels_per_column(), field_names_);
}

void OusterScanBatcher::recycle(OusterLidarScan&& scan) {
  if (scan.width == width_ && scan.height == format_.pixels_per_column() && scan.field_names == field_names_) {
    spare_ = std::move(scan);
  }
}

OusterLidarScan OusterScanBatcher::finish_frame() {
  // Columns not received in this frame may hold a recycled scan's data: zero them.
  const auto w = static_cast<std::size_t>(width_);
  for (std::size_t m = 0; m < w; ++m) {
    if (scan_.status[m] != 0) continue;
    for (auto& f : scan_.fields) {
      for (std::size_t r = 0; r < static_cast<std::size_t>(scan_.height); ++r) f[r * w + m] = 0;
    }
  }
  ++stats_.frames_completed;
  OusterLidarScan out = std::move(scan_);
  scan_ = take_spare();
  return out;
}

void OusterScanBatcher::start_frame(const OusterPacketHeader& header) {
  std::fill(scan_.timestamp_ns.begin(), scan_.timestamp_ns.end(), 0);
  std::fill(scan_.measurement_id.begin(), scan_.measurement_id.end(), 0);
  std::fill(scan_.status.begin(), scan_.status.end(), 0);
  std::fill(scan_.encoder_count.begin(), scan_.encoder_count.end(), 0);
  scan_.packets = 0;
  scan_.valid_columns = 0;
  scan_.frame_id = header.frame_id;
  scan_.init_id = header.init_id;
  in_progress_ = true;
}

Result<std::optional<OusterLidarScan>> OusterScanBatcher::add_packet(std::span<const std::byte> packet) {
  auto header = format_.parse_header(packet);
  if (!header) {
    ++stats_.packets_rejected;
    return header.error();
  }
  std::optional<OusterLidarScan> finished;
  if (!in_progress_) {
    start_frame(*header);
  } else if (header->init_id != scan_.init_id) {
    ++stats_.init_id_changes;
    finished = finish_frame();
    start_frame(*header);
  } else if (header->frame_id == ((scan_.frame_id + frame_id_mask_) & frame_id_mask_)) {
    ++stats_.packets_reordered_dropped;
    return finished;
  } else if (header->frame_id != scan_.frame_id) {
    finished = finish_frame();
    start_frame(*header);
  }
  ++stats_.packets_accepted;
  scan_.thermal_shutdown = header->thermal_shutdown;
  scan_.shot_limiting = header->shot_limiting;
  ++scan_.packets;
  add_columns(packet);
  return finished;
}

void OusterScanBatcher::add_columns(std::span<const std::byte> packet) {
  std::array<std::pair<int, std::size_t>, 256> accepted{};  // (column in packet, measurement id)
  std::size_t n = 0;
  for (int c = 0; c < format_.columns_per_packet(); ++c) {
    const OusterColumnHeader col = format_.column_header(packet, c);
    if (!col.valid()) {
      ++stats_.columns_invalid;
      continue;
    }
    if (col.measurement_id >= width_) {
      ++stats_.columns_out_of_range;
      continue;
    }
    const std::size_t m = col.measurement_id;
    if (scan_.status[m] == 0) ++scan_.valid_columns;
    scan_.timestamp_ns[m] = col.timestamp_ns;
    scan_.measurement_id[m] = col.measurement_id;
    scan_.status[m] = col.status;
    scan_.encoder_count[m] = col.encoder_count;
    accepted[n++] = {c, m};
  }
  if (n == 0) return;
  const std::span<const std::pair<int, std::size_t>> columns(accepted.data(), n);
  const auto w = static_cast<std::size_t>(width_);
  for (std::size_t f = 0; f < layouts_.size(); ++f) {
    const OusterFieldLayout& l = *layouts_[f];
    std::uint32_t* out = scan_.fields[f].data();
    switch (l.width_bytes) {
      case 1: extract<1>(packet.data(), format_, l, columns, out, w); break;
      case 2: extract<2>(packet.data(), format_, l, columns, out, w); break;
      default: extract<4>(packet.data(), format_, l, columns, out, w); break;
    }
  }
}

std::optional<OusterLidarScan> OusterScanBatcher::flush() {
  if (!in_progress_) return std::nullopt;
  in_progress_ = false;
  return finish_frame();
}

}  // namespace cairn::drivers
