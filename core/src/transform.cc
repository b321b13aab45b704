#include "cairn/core/transform.h"

#include <cmath>
#include <numbers>

namespace cairn {
namespace {
double normalize_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}
}  // namespace

Rigid2d::Rigid2d(const Eigen::Vector2d& translation, double angle_rad)
    : translation_(translation), angle_rad_(normalize_angle(angle_rad)) {}

Eigen::Matrix2d Rigid2d::rotation_matrix() const {
  return Eigen::Rotation2Dd(angle_rad_).toRotationMatrix();
}

Rigid2d Rigid2d::inverse() const {
  const Eigen::Matrix2d r_inv = rotation_matrix().transpose();
  return Rigid2d(-(r_inv * translation_), -angle_rad_);
}

Rigid2d Rigid2d::operator*(const Rigid2d& other) const {
  return Rigid2d(translation_ + rotation_matrix() * other.translation_, angle_rad_ + other.angle_rad_);
}

Eigen::Vector2d Rigid2d::operator*(const Eigen::Vector2d& point) const {
  return rotation_matrix() * point + translation_;
}

Rigid3d::Rigid3d(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation)
    : translation_(translation), rotation_(rotation.normalized()) {}

Rigid3d Rigid3d::from_translation_rpy(const Eigen::Vector3d& translation, double roll_rad, double pitch_rad,
                                      double yaw_rad) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX());
  return Rigid3d(translation, q);
}

Rigid3d Rigid3d::rotation_about_z(double angle_rad) {
  return Rigid3d(Eigen::Vector3d::Zero(), Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ())));
}

Eigen::Matrix4d Rigid3d::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation_.toRotationMatrix();
  m.topRightCorner<3, 1>() = translation_;
  return m;
}

Rigid3d Rigid3d::inverse() const {
  const Eigen::Quaterniond r_inv = rotation_.conjugate();
  return Rigid3d(-(r_inv * translation_), r_inv);
}

Rigid3d Rigid3d::operator*(const Rigid3d& other) const {
  return Rigid3d(rotation_ * other.translation_ + translation_, rotation_ * other.rotation_);
}

Eigen::Vector3f Rigid3d::operator*(const Eigen::Vector3f& point) const {
  return (rotation_ * point.cast<double>() + translation_).cast<float>();
}

}  // namespace cairn
