// Statistics the studies report: sample quantiles and the Wilson score interval of a rate.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace varp::engine {

inline constexpr double kZ95 = 1.959963984540054;  // the 0.975 quantile of the standard normal

/// Quantile p of sorted data: linear interpolation between order statistics at h = (n - 1) p
/// (Hyndman and Fan type 7, the default of R and NumPy). Precondition: sorted is not empty.
inline double quantile(const std::vector<double>& sorted, double p) {
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

/// Wilson score interval for k successes out of n at the normal quantile z. Exact ends at k = 0 and
/// k = n (where centre and half agree mathematically).
inline std::pair<double, double> wilson(std::size_t k, std::size_t n, double z = kZ95) {
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  return {k == 0 ? 0.0 : std::max(0.0, centre - half), k == n ? 1.0 : std::min(1.0, centre + half)};
}

/// min, the quantiles 0.05, 0.25, 0.5, 0.75, 0.95, max and the mean of a sample (all empty for an
/// empty sample).
struct Distribution {
  std::size_t count = 0;
  std::optional<double> min, q05, q25, median, q75, q95, max, mean;
};

inline Distribution distribution(std::vector<double> v) {
  Distribution d;
  d.count = v.size();
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  double sum = 0.0;
  for (const double x : v) sum += x;
  d.min = v.front();
  d.q05 = quantile(v, 0.05);
  d.q25 = quantile(v, 0.25);
  d.median = quantile(v, 0.5);
  d.q75 = quantile(v, 0.75);
  d.q95 = quantile(v, 0.95);
  d.max = v.back();
  d.mean = sum / static_cast<double>(v.size());
  return d;
}

}  // namespace varp::engine
