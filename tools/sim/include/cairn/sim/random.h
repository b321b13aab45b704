#pragma once
// Deterministic random streams: one std::mt19937_64 per simulated device, seeded from the run seed and a
// fixed stream index, so adding a sensor never changes another sensor's noise. Gaussians are drawn with
// a Box–Muller transform written here (std::normal_distribution is implementation-defined).

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace cairn::sim {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

class Random {
 public:
  Random(std::uint64_t seed, std::uint64_t stream) : engine_(splitmix64(seed ^ splitmix64(stream + 1))) {}

  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }
  double gaussian(double sigma = 1.0) {
    if (has_spare_) {
      has_spare_ = false;
      return spare_ * sigma;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2) * sigma;
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// Stream indices (fixed forever: changing one changes recordings).
inline constexpr std::uint64_t kStreamTrajectory = 1;
inline constexpr std::uint64_t kStreamVlp16 = 2;
inline constexpr std::uint64_t kStreamImu = 3;
inline constexpr std::uint64_t kStreamTracks = 4;
inline constexpr std::uint64_t kStreamRadar = 5;
inline constexpr std::uint64_t kStreamOuster = 6;
inline constexpr std::uint64_t kStreamOusterImu = 7;
inline constexpr std::uint64_t kStreamGpioIndex = 8;
inline constexpr std::uint64_t kStreamDosimeter = 9;

}  // namespace cairn::sim
