#pragma once
// Continuous-time trajectory (thesis 5.5.1): timestamped SE(3) control points c_i = [T_i, τ_i]; the pose
// at τ_i <= τ <= τ_{i+1} is
//   α = (τ - τ_i) / (τ_{i+1} - τ_i),  p(τ) = (1 - α) p_i + α p_{i+1},  R(τ) = slerp(α, R_i, R_{i+1}),
// with slerp(α, R_i, R_j) = R_i Exp(α Log(R_i^T R_j)) along the shorter arc.
//
// Templated on the scalar so Ceres automatic differentiation can evaluate poses of control points that
// are being optimised (T = double or ceres::Jet<double, N>). Times stay integer nanoseconds (cairn::Time)
// and α is computed in double: time is data, not a variable of the optimisation.
//
// Poses are T_frame_body: p_frame = R * p_body + p. Rotations must be unit quaternions.
// Not thread-safe; a plain value.

#include <algorithm>
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/estimation/so3.h"

namespace cairn::estimation {

template <typename T>
struct Pose3 {
  Eigen::Matrix<T, 3, 1> translation = Eigen::Matrix<T, 3, 1>::Zero();
  Eigen::Quaternion<T> rotation = Eigen::Quaternion<T>::Identity();

  Eigen::Matrix<T, 3, 1> operator*(const Eigen::Matrix<T, 3, 1>& point) const { return rotation * point + translation; }
};

// slerp(α, a, b) along the shorter arc; α = 0 gives a, α = 1 gives b (up to sign).
template <typename T>
Eigen::Quaternion<T> slerp(const T& alpha, const Eigen::Quaternion<T>& a, const Eigen::Quaternion<T>& b) {
  const Eigen::Matrix<T, 3, 1> delta = so3::log_quaternion(Eigen::Quaternion<T>(a.conjugate() * b));
  return a * so3::exp_quaternion(Eigen::Matrix<T, 3, 1>(alpha * delta));
}

// Linear position and slerp rotation between two poses.
template <typename T>
Pose3<T> interpolate(const T& alpha, const Pose3<T>& a, const Pose3<T>& b) {
  Pose3<T> out;
  out.translation = (T(1) - alpha) * a.translation + alpha * b.translation;
  out.rotation = slerp(alpha, a.rotation, b.rotation);
  return out;
}

template <typename T>
class ContinuousTrajectory {
 public:
  struct ControlPoint {
    Time time;
    Pose3<T> pose;
  };

  // Appends a control point; rejects a time not after the last one.
  Result<void> add(Time time, const Pose3<T>& pose) {
    if (!points_.empty() && time <= points_.back().time) {
      return Error{"control point time not after the last one"};
    }
    points_.push_back({time, pose});
    return {};
  }

  // Drops control points so that at most one lies before `time` (keeps interpolation at `time` valid).
  void trim_before(Time time) {
    const std::size_t first = segment_index(time).value_or(0);
    if (first > 0 && first < points_.size()) {
      points_.erase(points_.begin(), points_.begin() + static_cast<std::ptrdiff_t>(first));
    }
  }

  // Pose at `time`, or nullopt outside [front().time, back().time] (no extrapolation).
  std::optional<Pose3<T>> pose_at(Time time) const {
    const std::optional<std::size_t> i = segment_index(time);
    if (!i) {
      return std::nullopt;
    }
    if (*i + 1 == points_.size()) {
      return points_.back().pose;
    }
    const ControlPoint& a = points_[*i];
    const ControlPoint& b = points_[*i + 1];
    const double alpha = static_cast<double>((time - a.time).ns()) / static_cast<double>((b.time - a.time).ns());
    return interpolate(T(alpha), a.pose, b.pose);
  }

  // Index i of the segment [τ_i, τ_{i+1}) holding `time` (the last index at the last point's time).
  std::optional<std::size_t> segment_index(Time time) const {
    if (points_.empty() || time < points_.front().time || time > points_.back().time) {
      return std::nullopt;
    }
    const auto upper = std::upper_bound(points_.begin(), points_.end(), time,
                                        [](Time t, const ControlPoint& p) { return t < p.time; });
    return static_cast<std::size_t>(upper - points_.begin()) - 1;
  }

  const std::vector<ControlPoint>& control_points() const { return points_; }
  std::vector<ControlPoint>& mutable_control_points() { return points_; }
  bool empty() const { return points_.empty(); }
  std::size_t size() const { return points_.size(); }
  Time start_time() const { return points_.front().time; }
  Time end_time() const { return points_.back().time; }

 private:
  std::vector<ControlPoint> points_;
};

}  // namespace cairn::estimation
