#pragma once
// Differential-drive kinematics of a skid-steer / tracked robot with a slip-corrected track width.
//
// Model (symmetric instantaneous-centre-of-rotation model, as in Mandow et al., "Experimental
// kinematics for wheeled skid-steer mobile robots", IROS 2007): when a tracked vehicle turns, its
// tracks skid sideways, and the instantaneous centres of rotation of the left and right track lie
// further out than the track centre lines. With the ICRs at y = ±B_eff/2 and
//
//     B_eff = track_width_m × slip_factor          (slip_factor ≥ 1; 1 = no skid, ideal diff drive)
//
// the body twist in the base frame (x forward, z up, ROS convention) from the track ground speeds is
//
//     v = (v_r + v_l) / 2                 ω = (v_r − v_l) / B_eff
//
// and the inverse (for commands) is v_l = v − ω·B_eff/2, v_r = v + ω·B_eff/2. Longitudinal slip and
// an off-centre ICR (x_ICR ≠ 0) are not modelled; slip_factor is identified on the robot by turning in
// place through a measured angle (slip_factor = Σ(v_r − v_l)·dt / (track_width × Δθ)).

#include "cairn/core/measurements.h"
#include "cairn/core/time.h"

namespace cairn::drivers {

struct SkidSteerOptions {
  double track_width_m = 0.5;  // distance between the track centre lines (> 0)
  double slip_factor = 1.0;    // effective width / geometric width (≥ 1 on real tracks; > 0)
};

// Body velocity in the base frame: linear along x, angular about z (counter-clockwise positive).
struct BodyTwist {
  double linear_m_s = 0.0;
  double angular_rad_s = 0.0;
};

struct BodyTwistSample {
  Time receive_time;
  std::optional<Time> device_time;
  BodyTwist twist;
};

struct TrackSpeeds {
  double left_m_s = 0.0;
  double right_m_s = 0.0;
};

// Throws std::invalid_argument for a non-positive / non-finite width or slip factor (start-up check).
void validate(const SkidSteerOptions& options);

double effective_track_width_m(const SkidSteerOptions& options);
BodyTwist body_twist_from_tracks(const SkidSteerOptions& options, TrackSpeeds tracks);
TrackSpeeds tracks_from_body_twist(const SkidSteerOptions& options, BodyTwist twist);
BodyTwistSample body_twist_from_sample(const SkidSteerOptions& options, const TrackEncoderSample& sample);

}  // namespace cairn::drivers
