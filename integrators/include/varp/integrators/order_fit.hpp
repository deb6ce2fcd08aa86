// Empirical order of convergence: the least-squares slope of log(error) against log(step).
// Shared by the scheme tests (tests/integrators/lie_schemes_test.cpp) and the convergence study, so that both
// judge an order the same way.
#pragma once

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace varp {

struct SlopeFit {
  double slope = 0.0;      // d log(err) / d log(h): the empirical order
  double intercept = 0.0;  // log(err) at h = 1 (natural log)
  double residual = 0.0;   // RMS of the residuals of log(err) about the line (natural log units;
                           // 0.1 means the points scatter ~10% about a pure power law)
  std::size_t n = 0;       // number of points
};

/// Least-squares line through (log h_i, log err_i).
/// Preconditions: h.size() == err.size() >= 2, every h_i > 0 and err_i > 0, the h_i not all equal.
/// Throws std::invalid_argument otherwise (a zero error means the range reached exact arithmetic,
/// which the caller must not fit).
inline SlopeFit fit_loglog(const std::vector<double>& h, const std::vector<double>& err) {
  if (h.size() != err.size() || h.size() < 2)
    throw std::invalid_argument("fit_loglog: need two or more (h, err) pairs of equal count");
  const std::size_t n = h.size();
  double sx = 0.0, sy = 0.0;
  std::vector<double> X(n), Y(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(h[i] > 0.0) || !(err[i] > 0.0) || !std::isfinite(h[i]) || !std::isfinite(err[i]))
      throw std::invalid_argument("fit_loglog: steps and errors must be positive and finite");
    X[i] = std::log(h[i]);
    Y[i] = std::log(err[i]);
    sx += X[i];
    sy += Y[i];
  }
  const double mx = sx / static_cast<double>(n), my = sy / static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (X[i] - mx) * (X[i] - mx);
    sxy += (X[i] - mx) * (Y[i] - my);
  }
  if (!(sxx > 0.0)) throw std::invalid_argument("fit_loglog: the steps are all equal");
  SlopeFit f;
  f.n = n;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double rr = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = Y[i] - (f.intercept + f.slope * X[i]);
    rr += r * r;
  }
  f.residual = std::sqrt(rr / static_cast<double>(n));
  return f;
}

}  // namespace varp
