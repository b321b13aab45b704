#pragma once
// Rigid transforms on Eigen. Naming follows T_target_source: p_target = T_target_source * p_source.
// Rotations are kept as unit quaternions (3D) or an angle (2D) and renormalised on composition.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cairn {

class Rigid2d {
 public:
  Rigid2d() = default;
  Rigid2d(const Eigen::Vector2d& translation, double angle_rad);
  static Rigid2d identity() { return {}; }

  const Eigen::Vector2d& translation() const { return translation_; }
  double angle_rad() const { return angle_rad_; }
  Eigen::Matrix2d rotation_matrix() const;

  Rigid2d inverse() const;
  Rigid2d operator*(const Rigid2d& other) const;
  Eigen::Vector2d operator*(const Eigen::Vector2d& point) const;

 private:
  Eigen::Vector2d translation_ = Eigen::Vector2d::Zero();
  double angle_rad_ = 0.0;  // normalised to (-pi, pi]
};

class Rigid3d {
 public:
  Rigid3d() = default;
  Rigid3d(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation);
  static Rigid3d identity() { return {}; }
  // Roll about x, then pitch about y, then yaw about z (R = Rz * Ry * Rx), radians.
  static Rigid3d from_translation_rpy(const Eigen::Vector3d& translation, double roll_rad, double pitch_rad,
                                      double yaw_rad);
  static Rigid3d rotation_about_z(double angle_rad);

  const Eigen::Vector3d& translation() const { return translation_; }
  const Eigen::Quaterniond& rotation() const { return rotation_; }
  Eigen::Matrix4d matrix() const;

  Rigid3d inverse() const;
  Rigid3d operator*(const Rigid3d& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const { return rotation_ * point + translation_; }
  Eigen::Vector3f operator*(const Eigen::Vector3f& point) const;

 private:
  Eigen::Vector3d translation_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation_ = Eigen::Quaterniond::Identity();
};

}  // namespace cairn
