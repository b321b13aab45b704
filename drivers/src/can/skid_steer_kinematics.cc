#include "cairn/drivers/can/skid_steer_kinematics.h"

#include <cmath>
#include <stdexcept>

namespace cairn::drivers {

void validate(const SkidSteerOptions& options) {
  if (!std::isfinite(options.track_width_m) || options.track_width_m <= 0.0) {
    throw std::invalid_argument("track_width_m must be a positive number");
  }
  if (!std::isfinite(options.slip_factor) || options.slip_factor <= 0.0) {
    throw std::invalid_argument("slip_factor must be a positive number");
  }
}

double effective_track_width_m(const SkidSteerOptions& options) { return options.track_width_m * options.slip_factor; }

BodyTwist body_twist_from_tracks(const SkidSteerOptions& options, TrackSpeeds tracks) {
  return BodyTwist{0.5 * (tracks.right_m_s + tracks.left_m_s),
                   (tracks.right_m_s - tracks.left_m_s) / effective_track_width_m(options)};
}

TrackSpeeds tracks_from_body_twist(const SkidSteerOptions& options, BodyTwist twist) {
  const double half = 0.5 * effective_track_width_m(options) * twist.angular_rad_s;
  return TrackSpeeds{twist.linear_m_s - half, twist.linear_m_s + half};
}

BodyTwistSample body_twist_from_sample(const SkidSteerOptions& options, const TrackEncoderSample& sample) {
  return BodyTwistSample{sample.receive_time, sample.device_time,
                         body_twist_from_tracks(options, {sample.left_velocity_m_s, sample.right_velocity_m_s})};
}

}  // namespace cairn::drivers
