#include "cairn/mapping/evaluation/odometry_degradation.h"

#include <cmath>
#include <numbers>
#include <random>

namespace cairn::mapping {
namespace {

class Normal {
 public:
  explicit Normal(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    // Box-Muller on two uniforms in (0, 1].
    const double u1 = (static_cast<double>(engine_() >> 11) + 1.0) / 9007199254740992.0;
    const double u2 = static_cast<double>(engine_() >> 11) / 9007199254740992.0;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace

std::vector<Rigid2d> degrade_odometry(std::span<const Rigid2d> poses, const OdometryDegradationOptions& options) {
  std::vector<Rigid2d> out;
  out.reserve(poses.size());
  if (poses.empty()) return out;
  constexpr double kDegToRad = std::numbers::pi / 180.0;
  Normal normal(options.seed);
  const bool noisy = options.translation_noise_fraction > 0.0 || options.heading_noise_deg_per_sqrt_m > 0.0;
  out.push_back(poses[0]);
  for (std::size_t k = 1; k < poses.size(); ++k) {
    const Rigid2d d = poses[k - 1].inverse() * poses[k];
    const double distance = d.translation().norm();
    double scale = 1.0 + options.scale_error;
    double angle = d.angle_rad() + options.heading_bias_deg_per_m * kDegToRad * distance;
    if (noisy) {
      scale *= 1.0 + options.translation_noise_fraction * normal();
      angle += options.heading_noise_deg_per_sqrt_m * kDegToRad * std::sqrt(distance) * normal();
    }
    out.push_back(out.back() * Rigid2d(scale * d.translation(), angle));
  }
  return out;
}

}  // namespace cairn::mapping
