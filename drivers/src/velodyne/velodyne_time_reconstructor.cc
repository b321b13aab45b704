#include "cairn/drivers/velodyne/velodyne_time_reconstructor.h"

namespace cairn::drivers {
namespace {
constexpr std::int64_t kHourNs = 3600LL * 1'000'000'000LL;
constexpr std::int64_t kHalfHourUs = 1800LL * 1'000'000LL;

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}
}  // namespace

Time velodyne_time_from_top_of_hour(std::uint32_t us_past_hour, Time host_time) {
  const std::int64_t hour_start = floor_div(host_time.ns(), kHourNs) * kHourNs;
  std::int64_t t = hour_start + static_cast<std::int64_t>(us_past_hour) * 1000;
  const std::int64_t diff = t - host_time.ns();
  if (diff > kHourNs / 2) t -= kHourNs;
  if (diff < -kHourNs / 2) t += kHourNs;
  return Time::from_ns(t);
}

Time VelodyneTimeReconstructor::reconstruct(std::uint32_t us_past_hour, Time host_time) {
  if (mode_ == Mode::kTopOfHourFromHost) return velodyne_time_from_top_of_hour(us_past_hour, host_time);
  if (!anchored_) {
    anchored_ = true;
    anchor_ = host_time - Duration::microseconds(us_past_hour);
    previous_us_ = us_past_hour;
    hours_ = 0;
  }
  const std::int64_t delta = static_cast<std::int64_t>(us_past_hour) - static_cast<std::int64_t>(previous_us_);
  std::int64_t hours = hours_;
  if (delta < -kHalfHourUs) {
    ++hours_;  // counter wrapped at the top of the hour
    hours = hours_;
    previous_us_ = us_past_hour;
  } else if (delta > kHalfHourUs) {
    hours = hours_ - 1;  // late packet from before the wrap: keep the state
  } else if (delta > 0) {
    previous_us_ = us_past_hour;
  }
  return anchor_ + Duration::nanoseconds(hours * kHourNs) + Duration::microseconds(us_past_hour);
}

}  // namespace cairn::drivers
