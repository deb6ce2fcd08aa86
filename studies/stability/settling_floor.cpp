#include "varp/studies/stability/settling_floor.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "varp/sim/linearize.hpp"
#include "varp/sim/parameters.hpp"

namespace varp::studies {

namespace {

/// The roots of the monic polynomial s^n + c[n-1] s^(n-1) + ... + c[0]: the eigenvalues of its
/// companion matrix, by the one compiled copy of the dynamic-size eigen solver (linearize.hpp: a
/// fixed-size EigenSolver here would cost this file a minute of compilation per size). The solver
/// and the matrix are kept per thread and per size, so that the searches, which call this
/// thousands of times, allocate nothing after the first call.
template <int N>
std::array<std::complex<double>, N> monic_roots(const std::array<double, N>& c) {
  thread_local Eigen::MatrixXd A = Eigen::MatrixXd::Zero(N, N);
  thread_local Eigen::EigenSolver<Eigen::MatrixXd> es(N);
  A.setZero();
  for (int i = 1; i < N; ++i) A(i, i - 1) = 1.0;
  for (int i = 0; i < N; ++i) A(i, N - 1) = -c[static_cast<std::size_t>(i)];
  es.compute(A, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("settling floor: the companion roots did not converge");
  std::array<std::complex<double>, N> r;
  for (int i = 0; i < N; ++i) r[static_cast<std::size_t>(i)] = es.eigenvalues()(i);
  return r;
}

/// (s^2 + d s)(s^2 + mu s + C1) + g C2 = s^4 + (d + mu) s^3 + (C1 + d mu) s^2 + d C1 s + g C2.
std::array<std::complex<double>, 4> horizontal(double d, double mu, double C1, double gC2) {
  return monic_roots<4>({gC2, d * C1, C1 + d * mu, d + mu});
}

double max_real(const auto& roots) {
  double a = -INFINITY;
  for (const auto& r : roots) a = std::max(a, r.real());
  return a;
}

double min_real(const auto& roots) {
  double a = INFINITY;
  for (const auto& r : roots) a = std::min(a, r.real());
  return a;
}

std::pair<double, double> bounds_of(const char* name) {
  const ParamSpec* p = find_param(name);
  if (!p || !p->search_bounds) throw std::logic_error(std::string("no search bounds for ") + name);
  return *p->search_bounds;
}

/// A point of the horizontal search in log coordinates (log C1, log mu, log C2).
using LogGains = std::array<double, 3>;

double slow_horizontal(double d, double g, const LogGains& u) {
  return max_real(horizontal(d, std::exp(u[1]), std::exp(u[0]), g * std::exp(u[2])));
}

/// The best slowest real part of a horizontal channel with drag rate d over the box: the best
/// point of a log grid, then a compass search (each coordinate +-h, h halved when no move helps).
ChannelBest best_horizontal(double d, double g, const FloorBox& box, int n) {
  const std::array<std::pair<double, double>, 3> lo_hi{
      {{std::log(box.C1.first), std::log(box.C1.second)},
       {std::log(box.mu.first), std::log(box.mu.second)},
       {std::log(box.C2.first), std::log(box.C2.second)}}};
  const auto at = [&](int k, int i) {
    return lo_hi[k].first + (lo_hi[k].second - lo_hi[k].first) * i / (n - 1);
  };
  LogGains best{};
  double f = INFINITY;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const LogGains u{at(0, i), at(1, j), at(2, k)};
        const double a = slow_horizontal(d, g, u);
        if (a < f) f = a, best = u;
      }
  // Steps as fractions of each coordinate's grid spacing, halved when no move helps.
  for (double h = 0.5; h > 1e-10;) {
    bool moved = false;
    for (int k = 0; k < 3; ++k)
      for (const double step : {h, -h}) {
        LogGains u = best;
        const double spacing = (lo_hi[k].second - lo_hi[k].first) / (n - 1);
        u[k] = std::clamp(u[k] + step * spacing, lo_hi[k].first, lo_hi[k].second);
        const double a = slow_horizontal(d, g, u);
        if (a < f) f = a, best = u, moved = true;
      }
    if (!moved) h *= 0.5;
  }
  ChannelBest b;
  b.abscissa = f;
  b.C1 = std::exp(best[0]);
  b.mu = std::exp(best[1]);
  b.C2 = std::exp(best[2]);
  b.fast = min_real(horizontal(d, b.mu, b.C1, g * b.C2));
  return b;
}

/// s^2 + d s + g C_eta: the real part -d/2 for every C_eta >= d^2 / (4 g), slower below.
ChannelBest best_vertical(double d, double g, const FloorBox& box) {
  ChannelBest b;
  b.Ceta = std::clamp(d * d / (4.0 * g), box.Ceta.first, box.Ceta.second);
  b.abscissa = max_real(monic_roots<2>({g * b.Ceta, d}));
  return b;
}

}  // namespace

double HoverChannelPoles::abscissa() const { return channel_abscissae(*this).maxCoeff(); }

HoverChannelPoles hover_channel_poles(const Config& cfg) {
  const VehicleParams& v = cfg.vehicle;
  const auto& k = cfg.gains;
  HoverChannelPoles p;
  p.x = horizontal(v.drag.x() / v.mass, k.mu, k.C1, v.g * k.C2);
  p.y = horizontal(v.drag.y() / v.mass, k.mu, k.C1, v.g * k.C2);
  p.z = monic_roots<2>({v.g * k.Ceta, v.drag.z() / v.mass});
  return p;
}

double drag_floor_abscissa(const Config& cfg) { return drag_floor_rates(cfg).maxCoeff(); }

double settling_floor_s(double abscissa, double d0, double tol) {
  if (!(abscissa < 0.0) || !(tol > 0.0) || !(d0 > tol))
    throw std::invalid_argument("settling_floor_s: needs abscissa < 0 and 0 < tol < d0");
  return std::log(d0 / tol) / -abscissa;
}

Vec3 channel_abscissae(const HoverChannelPoles& p) { return {max_real(p.x), max_real(p.y), max_real(p.z)}; }

Vec3 drag_floor_rates(const Config& cfg) { return -cfg.vehicle.drag / (2.0 * cfg.vehicle.mass); }

double channel_settling_floor_s(const Vec3& delta, const Vec3& rate, double tol) {
  if (!(tol > 0.0)) throw std::invalid_argument("channel_settling_floor_s: needs tol > 0");
  double t = 0.0;
  for (int c = 0; c < 3; ++c)
    if (std::fabs(delta[c]) > tol) t = std::max(t, settling_floor_s(rate[c], std::fabs(delta[c]), tol));
  return t;
}

double flight_settling_floor_s(const Config& cfg) {
  const Vec3& target = cfg.target.final_target();
  return channel_settling_floor_s(target - cfg.init.q, drag_floor_rates(cfg), cfg.sim.arrive_tol);
}

FloorBox search_box() {
  return {bounds_of("gains.C1"), bounds_of("gains.mu"), bounds_of("gains.C2"), bounds_of("gains.Ceta")};
}

BoxFloor best_over_box(const Config& cfg, const FloorBox& box, int grid_points) {
  if (grid_points < 2) throw std::invalid_argument("best_over_box: needs at least 2 grid points");
  const VehicleParams& v = cfg.vehicle;
  const Vec3 floor = drag_floor_rates(cfg);
  BoxFloor b{best_horizontal(v.drag.x() / v.mass, v.g, box, grid_points),
             best_horizontal(v.drag.y() / v.mass, v.g, box, grid_points),
             best_vertical(v.drag.z() / v.mass, v.g, box)};
  b.x.drag_floor = floor.x();
  b.y.drag_floor = floor.y();
  b.z.drag_floor = floor.z();
  return b;
}

}  // namespace varp::studies
