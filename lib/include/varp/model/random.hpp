// Seeded randomness that gives the same numbers on every platform and standard library:
// std::mt19937_64's output sequence is fixed by the standard, but std::*_distribution is not, so
// the draws are made here from the raw 64-bit output.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "varp/lie/types.hpp"

namespace varp {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : eng_(seed) {}
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller, one value per call).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * so3::kPi * u2);
  }
  /// Uniformly distributed unit vector in R^3.
  Vec3 unit_vector() {
    const double z = uniform(-1.0, 1.0), phi = uniform(0.0, 2.0 * so3::kPi);
    const double s = std::sqrt(1.0 - z * z);
    return Vec3(s * std::cos(phi), s * std::sin(phi), z);
  }

 private:
  std::mt19937_64 eng_;
};

/// Per-evaluation seed derived from a study seed and an index (splitmix64), independent of
/// thread or process order.
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (index + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace varp
