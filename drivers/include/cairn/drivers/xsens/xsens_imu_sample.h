#pragma once
// XsensMtData2 → cairn::ImuSample, and the device clock from SampleTimeFine (protocols.md §3.7: 10 kHz
// ticks, u32, wraps after ≈ 4.97 days).
//
// Mapping: angular_velocity_rad_s = RateOfTurn, linear_acceleration_m_s2 = Acceleration (both sensor
// frame, as sent). orientation = Quaternion, else EulerAngles (roll, pitch, yaw in degrees, composed as
// Rz(yaw)·Ry(pitch)·Rx(roll)); expressed relative to ENU: a NED or NWU output (coordinate bits of the
// XDI) is rotated into ENU. RotationMatrix is not used (its element order is unverified, §3.5).

#include <cstdint>
#include <optional>

#include "cairn/core/measurements.h"
#include "cairn/core/time.h"
#include "cairn/drivers/xsens/xsens_mtdata2.h"

namespace cairn::drivers {

inline constexpr std::int64_t kXsensSampleTimeFineTickNs = 100000;  // 10 kHz

// SampleTimeFine ticks as device time (no unwrapping).
inline Time xsens_sample_time_fine_to_time(std::uint64_t ticks) {
  return Time::from_ns(static_cast<std::int64_t>(ticks) * kXsensSampleTimeFineTickNs);
}

// Unwraps the u32 SampleTimeFine counter into a monotonically increasing tick count. A backward step
// of less than half the range is treated as reordering and returned as is (not a wrap).
class XsensSampleTimeUnwrapper {
 public:
  std::uint64_t unwrap(std::uint32_t ticks);
  void reset() { initialised_ = false; }

 private:
  bool initialised_ = false;
  std::uint32_t last_ = 0;
  std::uint64_t wraps_ = 0;
};

// The orientation in `m` as a quaternion from the sensor frame to ENU, when the message carries one.
std::optional<Eigen::Quaterniond> xsens_orientation_enu(const XsensMtData2& m);

// An ImuSample when `m` has both RateOfTurn and Acceleration, else nullopt. device_time comes from
// SampleTimeFine: unwrapped through `clock` when given, else the raw tick count.
std::optional<ImuSample> to_imu_sample(const XsensMtData2& m, Time receive_time,
                                       XsensSampleTimeUnwrapper* clock = nullptr);

}  // namespace cairn::drivers
