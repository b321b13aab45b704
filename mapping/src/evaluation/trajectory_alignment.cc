#include "cairn/mapping/evaluation/trajectory_alignment.h"

#include <cmath>
#include <string>

#include <Eigen/SVD>

namespace cairn::mapping {
namespace {

template <int D>
void solve_rotation_translation(std::span<const Eigen::Vector3d> estimate, std::span<const Eigen::Vector3d> reference,
                                Eigen::Matrix<double, D, D>& rotation, Eigen::Matrix<double, D, 1>& translation) {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;
  Vec mean_e = Vec::Zero();
  Vec mean_r = Vec::Zero();
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    mean_e += estimate[i].template head<D>();
    mean_r += reference[i].template head<D>();
  }
  const double n = static_cast<double>(estimate.size());
  mean_e /= n;
  mean_r /= n;
  Mat cross = Mat::Zero();  // sum (r - mean_r)(e - mean_e)^T
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    cross += (reference[i].template head<D>() - mean_r) * (estimate[i].template head<D>() - mean_e).transpose();
  }
  const Eigen::JacobiSVD<Mat> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat s = Mat::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) s(D - 1, D - 1) = -1.0;  // no reflection
  rotation = svd.matrixU() * s * svd.matrixV().transpose();
  translation = mean_r - rotation * mean_e;
}

}  // namespace

Result<Rigid3d> align_positions(std::span<const Eigen::Vector3d> estimate, std::span<const Eigen::Vector3d> reference,
                                AlignmentKind kind) {
  if (estimate.size() != reference.size()) {
    return Error{"alignment needs corresponding points: " + std::to_string(estimate.size()) + " vs " +
                 std::to_string(reference.size())};
  }
  if (kind == AlignmentKind::kNone) return Rigid3d::identity();
  if (kind == AlignmentKind::kSe2) {
    if (estimate.size() < 2) return Error{"SE(2) alignment needs at least 2 poses"};
    Eigen::Matrix2d r;
    Eigen::Vector2d t;
    solve_rotation_translation<2>(estimate, reference, r, t);
    return Rigid3d::from_translation_rpy({t.x(), t.y(), 0.0}, 0.0, 0.0, std::atan2(r(1, 0), r(0, 0)));
  }
  if (estimate.size() < 3) return Error{"SE(3) alignment needs at least 3 poses"};
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  solve_rotation_translation<3>(estimate, reference, r, t);
  return Rigid3d(t, Eigen::Quaterniond(r).normalized());
}

}  // namespace cairn::mapping
