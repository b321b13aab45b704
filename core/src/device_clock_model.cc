#include "cairn/core/device_clock_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cairn {
namespace {
// Floor division for a possibly negative numerator.
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

// z of the cross product (b − a) × (c − a); ≤ 0 means b is not below the segment a–c.
double cross(const auto& a, const auto& b, const auto& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}
}  // namespace

DeviceClockModel::DeviceClockModel(DeviceClockModelOptions options) : options_(options) {
  if (options_.bin_duration <= Duration()) throw std::invalid_argument("DeviceClockModel: bin_duration must be > 0");
  if (options_.window_bins < 2) throw std::invalid_argument("DeviceClockModel: window_bins must be >= 2");
  if (options_.jump_threshold <= Duration()) throw std::invalid_argument("DeviceClockModel: jump_threshold must be > 0");
  if (options_.jump_confirm_samples == 0) throw std::invalid_argument("DeviceClockModel: jump_confirm_samples must be >= 1");
  bins_.resize(options_.window_bins);
  scratch_.reserve(options_.window_bins + 1);
  hull_.reserve(options_.window_bins + 1);
  candidate_device_.reserve(options_.jump_confirm_samples);
  candidate_receive_.reserve(options_.jump_confirm_samples);
}

void DeviceClockModel::clear_estimate() {
  initialised_ = false;
  head_ = 0;
  count_ = 0;
  current_valid_ = false;
  intercept_ = 0.0;
  slope_ = 0.0;
}

void DeviceClockModel::reset() {
  clear_estimate();
  candidate_device_.clear();
  candidate_receive_.clear();
}

double DeviceClockModel::x_of(Time device_time) const {
  return static_cast<double>((device_time - origin_device_).ns()) * 1e-9;
}

void DeviceClockModel::start(Time device_time, Time receive_time) {
  clear_estimate();
  initialised_ = true;
  origin_device_ = device_time;
  origin_offset_ns_ = (receive_time - device_time).ns();
  current_bin_ = 0;
  add_point(device_time, receive_time);
}

void DeviceClockModel::add_point(Time device_time, Time receive_time) {
  const Point p{x_of(device_time), static_cast<double>((receive_time - device_time).ns() - origin_offset_ns_)};
  const std::int64_t bin = floor_div((device_time - origin_device_).ns(), options_.bin_duration.ns());
  bool changed = false;
  if (!current_valid_) {
    current_ = p;
    current_bin_ = bin;
    current_valid_ = true;
    changed = true;
  } else if (bin > current_bin_) {
    // Close the open bin into the ring (the oldest falls out when full).
    bins_[(head_ + count_) % bins_.size()] = current_;
    if (count_ < bins_.size()) {
      ++count_;
    } else {
      head_ = (head_ + 1) % bins_.size();
    }
    current_ = p;
    current_bin_ = bin;
    changed = true;
  } else if (p.y < current_.y) {  // same bin (or a slightly reordered earlier one): keep the minimum
    current_ = p;
    changed = true;
  }
  if (changed) refit();
  stats_.used += 1;
  last_x_ = p.x;
  last_device_ = device_time;
}

void DeviceClockModel::refit() {
  scratch_.clear();
  for (std::size_t i = 0; i < count_; ++i) scratch_.push_back(bins_[(head_ + i) % bins_.size()]);
  if (current_valid_) scratch_.push_back(current_);
  // Bins are in increasing x; a reordered sample can leave the open bin slightly behind its predecessor.
  std::sort(scratch_.begin(), scratch_.end(), [](const Point& a, const Point& b) { return a.x < b.x; });
  double min_y = scratch_.front().y;
  double mean_x = 0.0;
  for (const Point& p : scratch_) {
    min_y = std::min(min_y, p.y);
    mean_x += p.x;
  }
  mean_x /= static_cast<double>(scratch_.size());
  // Lower hull, monotone chain.
  hull_.clear();
  for (const Point& p : scratch_) {
    while (hull_.size() >= 2 && cross(hull_[hull_.size() - 2], hull_.back(), p) <= 0.0) hull_.pop_back();
    if (!hull_.empty() && hull_.back().x == p.x) {
      if (p.y < hull_.back().y) hull_.back() = p;
      continue;
    }
    hull_.push_back(p);
  }
  slope_ = 0.0;
  intercept_ = min_y;
  if (hull_.size() < 2) return;
  std::size_t edge = 0;
  while (edge + 2 < hull_.size() && hull_[edge + 1].x < mean_x) ++edge;
  const Point& a = hull_[edge];
  const Point& b = hull_[edge + 1];
  const double slope = (b.y - a.y) / (b.x - a.x);
  if (!std::isfinite(slope) || std::abs(slope) > options_.max_drift_ppm * 1000.0) return;
  slope_ = slope;
  intercept_ = a.y - slope * a.x;
}

bool DeviceClockModel::observe(Time device_time, Time receive_time) {
  ++stats_.samples;
  if (!initialised_) {
    start(device_time, receive_time);
    return true;
  }
  const double threshold = static_cast<double>(options_.jump_threshold.ns());
  const double y = static_cast<double>((receive_time - device_time).ns() - origin_offset_ns_);
  const double residual = y - line_at(x_of(device_time));
  const bool backwards = device_time < last_device_ - options_.jump_threshold;
  if (!backwards && std::abs(residual) <= threshold) {
    candidate_device_.clear();
    candidate_receive_.clear();
    add_point(device_time, receive_time);
    return true;
  }
  ++stats_.outliers;
  // Does this outlier agree with the ones before it (same new offset, time moving forward)?
  if (!candidate_device_.empty()) {
    const std::int64_t first_offset = (candidate_receive_.front() - candidate_device_.front()).ns();
    const std::int64_t offset = (receive_time - device_time).ns();
    const bool agrees = std::llabs(offset - first_offset) <= options_.jump_threshold.ns() &&
                        device_time > candidate_device_.back();
    if (!agrees) {
      candidate_device_.clear();
      candidate_receive_.clear();
    }
  }
  candidate_device_.push_back(device_time);
  candidate_receive_.push_back(receive_time);
  if (candidate_device_.size() >= options_.jump_confirm_samples) {
    start(candidate_device_.front(), candidate_receive_.front());
    for (std::size_t i = 1; i < candidate_device_.size(); ++i) add_point(candidate_device_[i], candidate_receive_[i]);
    candidate_device_.clear();
    candidate_receive_.clear();
    ++stats_.resets;
  }
  return false;
}

std::optional<Time> DeviceClockModel::to_host(Time device_time) const {
  if (!initialised_) return std::nullopt;
  const double offset = static_cast<double>(origin_offset_ns_) + line_at(x_of(device_time));
  return device_time + Duration::nanoseconds(std::llround(offset));
}

DeviceClockModelStats DeviceClockModel::stats() const {
  DeviceClockModelStats s = stats_;
  s.offset_ns = initialised_ ? static_cast<double>(origin_offset_ns_) + line_at(last_x_) : 0.0;
  s.drift_ppm = slope_ / 1000.0;
  s.bins = count_ + (current_valid_ ? 1 : 0);
  return s;
}

}  // namespace cairn
