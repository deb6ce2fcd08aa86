// Position targets q_t of eq. (62): fixed, shifting on approach (Section 3.9: when the drone is
// within a radius, default 0.30 m), or shifting at given (e.g. seeded random) times.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "varp/model/random.hpp"
#include "varp/lie/types.hpp"

namespace varp {

enum class TargetMode { fixed, on_approach, timed };

struct TargetSchedule {
  std::vector<Vec3> points{Vec3::Zero()};  // q_t sequence (m), world frame
  TargetMode mode = TargetMode::fixed;
  double radius = 0.30;              // on_approach: shift when |q_t - q| < radius (m)
  std::vector<double> switch_times;  // timed: target k+1 from switch_times[k] on (s)
  int index = 0;                     // on_approach: current target (discrete state)

  std::size_t size() const { return points.size(); }

  /// Index of the target in force at time t (right-continuous in t).
  int current_index(double t) const {
    if (mode == TargetMode::timed) {
      const auto k = std::upper_bound(switch_times.begin(), switch_times.end(), t) -
                     switch_times.begin();
      return static_cast<int>(std::min<std::ptrdiff_t>(k, static_cast<std::ptrdiff_t>(points.size()) - 1));
    }
    return index;
  }
  const Vec3& current(double t) const { return points[static_cast<std::size_t>(current_index(t))]; }

  /// Discrete update after an accepted step: shift on approach. Returns true if the target changed.
  bool update(double t, const Vec3& q_W) {
    if (mode != TargetMode::on_approach) return false;
    if (index + 1 < static_cast<int>(points.size()) && (current(t) - q_W).norm() < radius) {
      ++index;
      return true;
    }
    return false;
  }

  /// Next time-scheduled shift strictly after t (+inf if none).
  double next_event(double t) const {
    if (mode != TargetMode::timed) return std::numeric_limits<double>::infinity();
    const auto it = std::upper_bound(switch_times.begin(), switch_times.end(), t);
    return it == switch_times.end() ? std::numeric_limits<double>::infinity() : *it;
  }
};

/// n switch times with gaps drawn uniformly from [gap_min, gap_max] (s), from seed (reproducible on
/// every platform: see random.hpp).
inline std::vector<double> random_switch_times(std::size_t n, double gap_min, double gap_max,
                                               std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> times;
  double t = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    t += rng.uniform(gap_min, gap_max);
    times.push_back(t);
  }
  return times;
}

}  // namespace varp
