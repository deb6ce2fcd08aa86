#include "varp/studies/stability/settling_floor.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace varp::studies {

namespace {

/// The roots of the monic polynomial s^n + c[n-1] s^(n-1) + ... + c[0] (companion matrix).
template <int N>
std::array<std::complex<double>, N> monic_roots(const std::array<double, N>& c) {
  Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::Zero();
  for (int i = 1; i < N; ++i) A(i, i - 1) = 1.0;
  for (int i = 0; i < N; ++i) A(i, N - 1) = -c[static_cast<std::size_t>(i)];
  const Eigen::EigenSolver<Eigen::Matrix<double, N, N>> es(A, false);
  std::array<std::complex<double>, N> r;
  for (int i = 0; i < N; ++i) r[static_cast<std::size_t>(i)] = es.eigenvalues()(i);
  return r;
}

/// (s^2 + d s)(s^2 + mu s + C1) + g C2 = s^4 + (d + mu) s^3 + (C1 + d mu) s^2 + d C1 s + g C2.
std::array<std::complex<double>, 4> horizontal(double d, double mu, double C1, double gC2) {
  return monic_roots<4>({gC2, d * C1, C1 + d * mu, d + mu});
}

}  // namespace

double HoverChannelPoles::abscissa() const {
  double a = -INFINITY;
  for (const auto& p : x) a = std::max(a, p.real());
  for (const auto& p : y) a = std::max(a, p.real());
  for (const auto& p : z) a = std::max(a, p.real());
  return a;
}

HoverChannelPoles hover_channel_poles(const Config& cfg) {
  const VehicleParams& v = cfg.vehicle;
  const auto& k = cfg.gains;
  HoverChannelPoles p;
  p.x = horizontal(v.drag.x() / v.mass, k.mu, k.C1, v.g * k.C2);
  p.y = horizontal(v.drag.y() / v.mass, k.mu, k.C1, v.g * k.C2);
  p.z = monic_roots<2>({v.g * k.Ceta, v.drag.z() / v.mass});
  return p;
}

double drag_floor_abscissa(const Config& cfg) {
  const VehicleParams& v = cfg.vehicle;
  return -v.drag.minCoeff() / (2.0 * v.mass);
}

double settling_floor_s(double abscissa, double d0, double tol) {
  if (!(abscissa < 0.0) || !(tol > 0.0) || !(d0 > tol))
    throw std::invalid_argument("settling_floor_s: needs abscissa < 0 and 0 < tol < d0");
  return std::log(d0 / tol) / -abscissa;
}

}  // namespace varp::studies
