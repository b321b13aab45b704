#pragma once
// Makes good wheel odometry worse in a controlled way, to test whether SLAM corrects drift: the pose
// sequence is re-integrated from its own increments d_k = P_{k-1}^-1 P_k, each increment changed to
//     translation' = (1 + scale_error) t(d_k) (1 + n_t),  n_t ~ N(0, translation_noise_fraction^2)
//     angle'       = angle(d_k) + bias_rad_per_m |t(d_k)| + n_r sqrt(|t(d_k)|),
//                    n_r ~ N(0, (heading_noise_deg_per_sqrt_m in rad)^2)
// and composed from the unchanged first pose. With both noises zero the result is deterministic and
// the seed unused; with noise the sequence is reproducible for a given seed (std::mt19937_64 and a
// Box-Muller normal written here, so it does not depend on the standard library's distributions).
// A straight drive of length L thus ends with a heading error of bias * L.

#include <cstdint>
#include <span>
#include <vector>

#include "cairn/core/transform.h"

namespace cairn::mapping {

struct OdometryDegradationOptions {
  double scale_error = 0.03;                  // fraction added to every travelled distance
  double heading_bias_deg_per_m = 1.0;        // heading change added per metre travelled
  double translation_noise_fraction = 0.0;    // std-dev of the multiplicative distance noise
  double heading_noise_deg_per_sqrt_m = 0.0;  // std-dev of the heading random walk
  std::uint64_t seed = 1;
};

std::vector<Rigid2d> degrade_odometry(std::span<const Rigid2d> poses, const OdometryDegradationOptions& options);

}  // namespace cairn::mapping
