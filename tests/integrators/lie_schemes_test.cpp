// Properties of the Lie-group schemes: rkmk2, rkmk4 (rkmk.hpp), cf4 (cf4.hpp), cg3 (cg3.hpp), rkmk45
// and its fixed-step 5th-order member rkmk5-fixed (steppers/dormand_prince.hpp), rkmk8 and its
// fixed-step 8th-order member rkmk8-fixed (steppers/dop853.hpp), with lie-euler and euler-embedded
// (lie_euler.hpp) as the first-order baselines.
//
// Test problems (all "lively": initial rotations ~1 rad, rates ~1 rad/s, so that the errors are far
// from trivially small):
//  (a) the pure SO(3)-VARP closed loop, eq. 16 (So3VarpLoop), alpha = 0, two attractive attitudes
//      and one repulsive one, T = 2 s. Along the trajectory every distance to an attitude stays in
//      [0.63, 2.12] rad and |W| >= 0.27 rad/s, away from the cone points (d = 0), the cut loci
//      (d = pi) and W = 0, where the field is not smooth (so3_varp_loop.hpp). The attitudes come
//      from a seeded search for a configuration whose rkmk5 error reaches its asymptotic h^5 regime
//      above round-off (for many configurations the h^6 term of the Dormand-Prince weights keeps
//      the local slope above 5.2 down to errors ~1e-13; that is a property of the problem, not a
//      defect of a scheme, and it would make the order-5 check untestable in double precision).
//  (b) the double-VARP closed loop DoubleVarpLoop (eq. 68), default gains, from a tilted (0.39 rad),
//      yawed, rotating (1.06 rad/s) and moving state (it stays upright, R33 >= 0.78, and reaches
//      ~10 m/s and ~7 m within T), two impulses of 0.05 s (onset 0.3 s: on every grid dt0 / 2^k used here;
//      onset 0.7234 s: on none), T = 1.5 s. Non-autonomous only through the piecewise-constant
//      impulse, which integrate_const steps onto.
//  (c) the torque-free axisymmetric body (RigidBody, OS4 inertia), T = 5 s, against the closed
//      form of docs/integrators.md.
// Error = |Log(R_ref^T R)| + |x - x_ref| at the final time.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "varp/loops/double_varp_loop.hpp"
#include "varp/integrators/steppers/cf4.hpp"
#include "varp/integrators/steppers/cg3.hpp"
#include "varp/integrators/integrate_const.hpp"
#include "varp/integrators/steppers/lie_euler.hpp"
#include "varp/integrators/order_fit.hpp"
#include "varp/integrators/registry.hpp"
#include "varp/integrators/steppers/rkmk.hpp"
#include "varp/integrators/steppers/dop853.hpp"
#include "varp/integrators/steppers/dormand_prince.hpp"
#include "varp/integrators/integrate_adaptive.hpp"
#include "varp/loops/rigid_body.hpp"
#include "varp/loops/so3_varp_loop.hpp"
#include "state_error.hpp"

namespace {

using namespace varp;

// ---------------------------------------------------------------------------------------------
// Problems

constexpr double kTa = 2.0, kTb = 1.5, kTc = 5.0;

So3VarpLoop problem_a(LieState<3>& x0) {
  So3VarpLoop s;
  s.params.mu = 0.5;
  s.params.alpha = 0.0;
  VarpAttitude t1, t2, r1;
  t1.R = so3::Exp(Vec3(0.556, 0.442, -0.261));
  t1.Ca = 2.0;
  t1.la = 1.0;
  t2.R = so3::Exp(Vec3(-0.202, -0.039, -0.106));
  t2.Ca = 1.0;
  t2.la = 1.5;
  r1.R = so3::Exp(Vec3(-0.412, -0.341, 0.650));
  r1.Cr = 3.0;
  r1.lr = 1.0;
  s.params.attitudes = {t1, t2, r1};
  x0.R = so3::Exp(Vec3(0.313, 0.921, -0.612));  // 1.15 rad
  x0.x = Vec3(0.786, -0.854, -0.709);           // 1.36 rad/s
  return s;
}

DoubleVarpLoop problem_b(State& x0) {
  DoubleVarpLoop L;
  L.targets.points = {Vec3(2.0, -1.0, 1.0)};
  L.impulses = {Impulse{0.3, 0.05, Vec3(2.0, -1.5, 1.0)},
                Impulse{0.7234, 0.05, Vec3(-1.0, 2.0, -0.5)}};
  x0.R = so3::Exp(Vec3(0.3, -0.25, 0.5));  // 0.63 rad, tilt 0.39 rad
  W(x0) = Vec3(0.5, -0.4, 0.8);            // 1.06 rad/s
  q(x0) = Vec3::Zero();
  v(x0) = Vec3(0.5, -0.3, 0.2);
  return L;
}

RigidBody problem_c(LieState<3>& x0) {
  RigidBody b;  // OS4: Jx = Jy = 7.5e-3, Jz = 1.3e-2
  x0.R = so3::Exp(Vec3(0.4, 0.9, -0.3));
  x0.x = Vec3(1.2, -0.7, 1.5);
  return b;
}

/// (a) with a smooth explicit time dependence (a sinusoidal torque): a wrong stage time c_i only
/// shows on a field that depends on t within a step, which neither (a) nor (b) does ((b) is
/// piecewise autonomous).
struct ForcedSo3Varp {
  So3VarpLoop base;
  Vec3 amp = Vec3(0.5, -0.3, 0.4);
  double omega = 3.0;
  using state_type = LieState<3>;
  using deriv_type = LieTangent<3>;
  void operator()(const state_type& s, double t, deriv_type& d) const {
    base(s, t, d);
    d.x += std::sin(omega * t) * amp;
  }
};

using testing_support::state_error;

template <class St, class Sys>
typename Sys::state_type run_const(Sys sys, typename Sys::state_type x, double T, double dt) {
  St st;
  integrate_const(st, sys, x, 0.0, T, dt);
  return x;
}

/// A reference accurate far below every error fitted here: rkmk5-fixed at dt_ref, checked against
/// itself at dt_ref / 2 (their difference bounds the reference's error from above).
template <class Sys>
typename Sys::state_type reference(const Sys& sys, const typename Sys::state_type& x0, double T,
                                   double dt_ref, double max_self_diff) {
  const auto r1 = run_const<Rkmk5Fixed>(sys, x0, T, dt_ref);
  const auto r2 = run_const<Rkmk5Fixed>(sys, x0, T, dt_ref / 2);
  const double d = state_error(r1, r2);
  EXPECT_LT(d, max_self_diff) << "reference not converged";
  return r2;
}

struct OrderResult {
  SlopeFit fit;
  std::vector<double> dt, err;
};

/// Errors at the steps dts and their log-log slope.
template <class St, class Sys>
OrderResult measure_order_at(const Sys& sys, const typename Sys::state_type& x0, double T,
                             const typename Sys::state_type& ref, const std::vector<double>& dts) {
  OrderResult r;
  for (const double dt : dts) {
    r.dt.push_back(dt);
    r.err.push_back(state_error(run_const<St>(sys, x0, T, dt), ref));
  }
  r.fit = fit_loglog(r.dt, r.err);
  return r;
}

/// Errors at dt0 / 2^k, k = 0..levels-1, and their log-log slope.
template <class St, class Sys>
OrderResult measure_order(const Sys& sys, const typename Sys::state_type& x0, double T,
                          const typename Sys::state_type& ref, double dt0, int levels) {
  std::vector<double> dts;
  for (int k = 0; k < levels; ++k) dts.push_back(dt0 / std::pow(2.0, k));
  return measure_order_at<St>(sys, x0, T, ref, dts);
}

void print_order(const char* problem, const char* scheme, const OrderResult& r) {
  std::printf("  %s %-15s dt %.4g..%.4g  err %.2e..%.2e  slope %.3f (resid %.3f)\n", problem,
              scheme, r.dt.front(), r.dt.back(), r.err.front(), r.err.back(), r.fit.slope,
              r.fit.residual);
}

/// The order check itself: |slope - nominal| <= tol (0.2, 0.3 for order 8), with every error at
/// least 10 times the round-off floor of the problem (`floor`: where rkmk5-fixed's errors stop
/// decreasing as dt shrinks, measured: (a) 5e-15, (b) 4e-14, (c) 5e-15; (b) carries positions of
/// ~7 m and velocities of ~10 m/s), so that the fitted range is the truncation regime.
template <class St, class Sys>
void check_order_at(const char* problem, const Sys& sys, const typename Sys::state_type& x0, double T,
                    const typename Sys::state_type& ref, double floor, const std::vector<double>& dts,
                    double nominal, double tol = 0.2) {
  const OrderResult r = measure_order_at<St>(sys, x0, T, ref, dts);
  print_order(problem, St::name, r);
  EXPECT_NEAR(r.fit.slope, nominal, tol) << St::name << " on " << problem;
  EXPECT_GT(r.err.back(), 10.0 * floor)
      << St::name << " on " << problem << ": fit range reaches round-off";
}

/// check_order_at on the steps dt0 / 2^k, k = 0..levels-1.
template <class St, class Sys>
void check_order(const char* problem, const Sys& sys, const typename Sys::state_type& x0, double T,
                 const typename Sys::state_type& ref, double floor, double dt0, int levels,
                 double nominal) {
  std::vector<double> dts;
  for (int k = 0; k < levels; ++k) dts.push_back(dt0 / std::pow(2.0, k));
  check_order_at<St>(problem, sys, x0, T, ref, floor, dts, nominal);
}

constexpr double kFloorA = 5e-15, kFloorB = 4e-14, kFloorC = 5e-15;

// dt ranges (dt0 and 4-5 halvings), chosen per scheme so that the coarsest step is in the
// asymptotic regime and the finest error stays above 1e-13 (the measured tables are printed):
//   lie-euler, euler-embedded: 0.02 .. 0.00125; rkmk2: 0.05 .. 0.003125; cg3: 0.1 .. 0.00625;
//   rkmk4, cf4: 0.1 .. 0.00625; rkmk5-fixed: 0.1 .. 0.0125 on (a), (b), 0.05 .. 0.00625 on (c).

TEST(LieSchemes, EmpiricalOrderSo3Varp) {
  LieState<3> x0;
  const So3VarpLoop sys = problem_a(x0);
  const auto ref = reference(sys, x0, kTa, 1.0 / 512, 1e-14);
  check_order<LieEuler>("(a)", sys, x0, kTa, ref, kFloorA, 0.02, 5, 1.0);
  check_order<EulerEmbedded>("(a)", sys, x0, kTa, ref, kFloorA, 0.02, 5, 1.0);
  check_order<Rkmk2>("(a)", sys, x0, kTa, ref, kFloorA, 0.05, 5, 2.0);
  check_order<Cg3>("(a)", sys, x0, kTa, ref, kFloorA, 0.1, 5, 3.0);
  check_order<Rkmk4>("(a)", sys, x0, kTa, ref, kFloorA, 0.1, 5, 4.0);
  check_order<Cf4>("(a)", sys, x0, kTa, ref, kFloorA, 0.1, 5, 4.0);
  check_order<Rkmk5Fixed>("(a)", sys, x0, kTa, ref, kFloorA, 0.1, 4, 5.0);
}

TEST(LieSchemes, EmpiricalOrderDoubleVarpWithImpulses) {
  State x0;
  const DoubleVarpLoop sys = problem_b(x0);
  const auto ref = reference(sys, x0, kTb, 1.5 / 1024, 1e-13);
  check_order<LieEuler>("(b)", sys, x0, kTb, ref, kFloorB, 0.02, 5, 1.0);
  check_order<EulerEmbedded>("(b)", sys, x0, kTb, ref, kFloorB, 0.02, 5, 1.0);
  check_order<Rkmk2>("(b)", sys, x0, kTb, ref, kFloorB, 0.05, 5, 2.0);
  check_order<Cg3>("(b)", sys, x0, kTb, ref, kFloorB, 0.1, 5, 3.0);
  check_order<Rkmk4>("(b)", sys, x0, kTb, ref, kFloorB, 0.1, 5, 4.0);
  check_order<Cf4>("(b)", sys, x0, kTb, ref, kFloorB, 0.1, 5, 4.0);
  check_order<Rkmk5Fixed>("(b)", sys, x0, kTb, ref, kFloorB, 0.1, 4, 5.0);
}

TEST(LieSchemes, EmpiricalOrderRigidBodyClosedForm) {
  LieState<3> x0;
  const RigidBody sys = problem_c(x0);
  const auto ref = rigid_body_axisymmetric(sys.J, x0, kTc);
  check_order<LieEuler>("(c)", sys, x0, kTc, ref, kFloorC, 0.02, 5, 1.0);
  check_order<EulerEmbedded>("(c)", sys, x0, kTc, ref, kFloorC, 0.02, 5, 1.0);
  check_order<Rkmk2>("(c)", sys, x0, kTc, ref, kFloorC, 0.05, 5, 2.0);
  check_order<Cg3>("(c)", sys, x0, kTc, ref, kFloorC, 0.1, 5, 3.0);
  check_order<Rkmk4>("(c)", sys, x0, kTc, ref, kFloorC, 0.1, 5, 4.0);
  check_order<Cf4>("(c)", sys, x0, kTc, ref, kFloorC, 0.1, 5, 4.0);
  check_order<Rkmk5Fixed>("(c)", sys, x0, kTc, ref, kFloorC, 0.05, 4, 5.0);
}

// Order 8 (rkmk8-fixed), criterion |slope - 8| <= 0.3. Its errors fall by 256 per halving of the
// step and reach round-off within three halvings of the asymptotic range's start, so the steps
// here are spaced by ratios 1.2-1.5 instead of 2, and every segment between events is a multiple
// of every step (a segment takes ceil(L / dt) equal steps: with L / dt not an integer the actual
// steps would scatter between dt / 2 and dt and blur the fit).
//  (b8) problem (b) with both impulses lasting 0.4 s, at 0.4 s and 1.2 s, T = 2 s (every event
//       on the grid 0.4 / m): with (b)'s 0.05 s impulses every step above 0.05 s covers an
//       impulse in one step of 0.05 s whatever dt, and below 0.05 s the errors are at round-off.
//       Steps 0.4 / m, m = 2..6 (measured 2.1e-8 .. 3.5e-12; the floor, where halving no longer
//       helps, is 5e-14 as for (b): rkmk5-fixed and rkmk8-fixed references differ by 7e-14).
//  (c)  the torque-free body over T = 5 s in n = 8 .. 24 steps (0.625 .. 0.21 s; measured
//       3.9e-8 .. 5.7e-12; at 0.156 s the error is 5.7e-13 and at 0.078 s round-off, 1e-14).
// Not (a): its errors fall faster than h^8 (local slopes 8.6-8.8 from 0.5 s down to round-off),
// the h^9 term of the weights dominating; as for rkmk5-fixed, a property of the problem.
constexpr double kTb8 = 2.0, kFloorB8 = 5e-14;

DoubleVarpLoop problem_b8(State& x0) {
  DoubleVarpLoop L = problem_b(x0);
  L.impulses = {Impulse{0.4, 0.4, Vec3(2.0, -1.5, 1.0)}, Impulse{1.2, 0.4, Vec3(-1.0, 2.0, -0.5)}};
  return L;
}

TEST(LieSchemes, EmpiricalOrderEightDoubleVarpWithImpulses) {
  State x0;
  const DoubleVarpLoop sys = problem_b8(x0);
  const auto ref = reference(sys, x0, kTb8, kTb8 / 2048, 1e-13);
  std::vector<double> dts;
  for (int m = 2; m <= 6; ++m) dts.push_back(0.4 / m);
  check_order_at<Rkmk8Fixed>("(b8)", sys, x0, kTb8, ref, kFloorB8, dts, 8.0, 0.3);
}

TEST(LieSchemes, EmpiricalOrderEightRigidBodyClosedForm) {
  LieState<3> x0;
  const RigidBody sys = problem_c(x0);
  const auto ref = rigid_body_axisymmetric(sys.J, x0, kTc);
  std::vector<double> dts;
  for (int n : {8, 10, 12, 16, 20, 24}) dts.push_back(kTc / n);
  check_order_at<Rkmk8Fixed>("(c)", sys, x0, kTc, ref, kFloorC, dts, 8.0, 0.3);
}

/// The closed form itself (it is the reference of (c), so it is checked independently): it
/// satisfies the ODE (its time derivative, by central differences, equals the field) and conserves
/// the energy and the spatial angular momentum.
TEST(LieSchemes, RigidBodyClosedFormSolvesTheOde) {
  LieState<3> x0;
  const RigidBody sys = problem_c(x0);
  const double e = 1e-5;
  for (double t : {0.3, 1.7, 4.2}) {
    const auto xm = rigid_body_axisymmetric(sys.J, x0, t - e);
    const auto xp = rigid_body_axisymmetric(sys.J, x0, t + e);
    const auto x = rigid_body_axisymmetric(sys.J, x0, t);
    LieTangent<3> d;
    sys(x, t, d);
    // Central differences: truncation ~ e^2 |x'''| / 6 ~ 1e-10, cancellation ~ u / e ~ 1e-11.
    const Vec3 xi_fd = so3::Log(xm.R.transpose() * xp.R) / (2 * e);
    EXPECT_LT((xi_fd - d.xi).norm(), 1e-8);
    EXPECT_LT(((xp.x - xm.x) / (2 * e) - d.x).norm(), 1e-8);
    EXPECT_NEAR(sys.energy(x), sys.energy(x0), 1e-15);
    EXPECT_LT((sys.spatial_momentum(x) - sys.spatial_momentum(x0)).norm(), 1e-15);
  }
}

/// The Lyapunov identity behind the energy test, including self-propulsion: along the flow of
/// So3VarpLoop, dE/dt = 2 W.Wdot + dV/dt equals energy_rate() = -2 mu |W|^2 + sqrt(2) alpha |W|
/// (dV/dt by central differences along R Exp(s W); truncation ~ eps^2 |V'''| ~ 1e-10, rounding
/// ~ u / eps ~ 1e-11, so 1e-8 separates round-off from a wrong gradient or a factor sqrt 2).
TEST(LieSchemes, So3VarpEnergyRateIdentity) {
  LieState<3> x0;
  So3VarpLoop sys = problem_a(x0);
  sys.params.alpha = 0.3;
  const double eps = 1e-5;
  for (const Vec3& rv : {Vec3(0.313, 0.921, -0.612), Vec3(1.0, -0.5, 0.3), Vec3(-0.7, 0.2, 1.1)}) {
    LieState<3> s;
    s.R = so3::Exp(rv);
    s.x = Vec3(0.4, -0.9, 0.5);
    LieTangent<3> d;
    sys(s, 0.0, d);
    const double dV = (so3_varp_potential(sys.params, s.R * so3::Exp(eps * s.x)) -
                       so3_varp_potential(sys.params, s.R * so3::Exp(-eps * s.x))) /
                      (2 * eps);
    EXPECT_NEAR(2.0 * s.x.dot(d.x) + dV, sys.energy_rate(s), 1e-8);
  }
}

/// rkmk4's dexp^-1 is the series v + 1/2 w x v + 1/12 w x (w x v) (rkmk.hpp); its first dropped
/// term is -1/720 ad_w^4 v (B_3 = 0), so against the closed form the difference is at most
/// |w|^4 |v| / 720 (to the next term, |w|^6 |v| / 30240) and shrinks 16-fold when w halves.
TEST(LieSchemes, TruncatedDexpInvDiffersFromTheClosedFormByItsFirstDroppedTerm) {
  const Vec3 dir = Vec3(0.3, -0.8, 0.52).normalized(), v(0.7, 0.2, -1.1);
  double prev = 0.0;
  for (const double a : {0.2, 0.1, 0.05}) {
    const Vec3 w = a * dir;
    const double diff = (detail::dexp_inv_series(w, v) - so3::dexp_inv(w, v)).norm();
    const double bound = std::pow(a, 4) * v.norm() / 720.0;
    EXPECT_LE(diff, bound * (1.0 + a * a)) << "|w| = " << a;
    EXPECT_GE(diff, 0.1 * bound) << "|w| = " << a << ": v is not parallel to w";
    if (prev > 0.0) {
      EXPECT_NEAR(prev / diff, 16.0, 0.5) << "|w| = " << a;
    }
    prev = diff;
  }
}

// ---------------------------------------------------------------------------------------------
// Deliberately wrong schemes: the same slope fit must flag them (slope < nominal - 0.2).

/// RK4 with the third stage time c3 = 0.6 instead of 1/2 (the a_ij are left correct).
struct WrongC3Tableau : Rk4Tableau {
  static constexpr const char* name = "rk4-wrong-c3";
  static constexpr std::array<double, 4> c{0.0, 0.5, 0.6, 1.0};
};
/// RK4 with the weights of stages 2 and 3 perturbed by +-0.05 (sum b = 1 and sum b c = 1/2 still
/// hold; sum b_i a_ij c_j = 1/6 does not: an order-2 method).
struct WrongBTableau : Rk4Tableau {
  static constexpr const char* name = "rk4-wrong-b";
  static constexpr std::array<double, 4> b{1.0 / 6.0, 1.0 / 3.0 + 0.05, 1.0 / 3.0 - 0.05,
                                           1.0 / 6.0};
};

TEST(LieSchemes, SlopeFitDetectsWrongStageTime) {
  LieState<3> x0;
  ForcedSo3Varp sys;
  sys.base = problem_a(x0);
  const auto ref = reference(sys, x0, kTa, 1.0 / 512, 1e-14);
  const OrderResult good = measure_order<Rkmk4>(sys, x0, kTa, ref, 0.1, 5);
  const OrderResult bad = measure_order<Rkmk<WrongC3Tableau>>(sys, x0, kTa, ref, 0.1, 5);
  print_order("(a)+sin", "rkmk4", good);
  print_order("(a)+sin", "rk4-wrong-c3", bad);
  EXPECT_NEAR(good.fit.slope, 4.0, 0.2);  // the problem itself is fine for the fit
  EXPECT_LT(bad.fit.slope, 4.0 - 0.2);    // sum b c = 0.533 != 1/2: order 1 in t
}

TEST(LieSchemes, SlopeFitDetectsWrongWeight) {
  State x0;
  const DoubleVarpLoop sys = problem_b(x0);
  const auto ref = reference(sys, x0, kTb, 1.5 / 1024, 1e-13);
  const OrderResult bad = measure_order<Rkmk<WrongBTableau>>(sys, x0, kTb, ref, 0.1, 5);
  print_order("(b)", "rk4-wrong-b", bad);
  EXPECT_LT(bad.fit.slope, 4.0 - 0.2);
}

TEST(LieSchemes, SlopeFitHelper) {
  // Exact power law: slope and intercept recovered, zero residual.
  const std::vector<double> h{0.1, 0.05, 0.025, 0.0125};
  std::vector<double> e;
  for (double x : h) e.push_back(3.0 * std::pow(x, 4));
  const SlopeFit f = fit_loglog(h, e);
  EXPECT_NEAR(f.slope, 4.0, 1e-12);
  EXPECT_NEAR(std::exp(f.intercept), 3.0, 1e-10);
  EXPECT_LT(f.residual, 1e-12);
  // A kinked sequence has a visible residual.
  e[3] *= 10.0;
  EXPECT_GT(fit_loglog(h, e).residual, 0.3);
  EXPECT_THROW(fit_loglog({0.1, 0.05}, {1e-3, 0.0}), std::invalid_argument);
  EXPECT_THROW(fit_loglog({0.1}, {1e-3}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Adaptive rkmk45 and rkmk8 (the properties of the driver and the pair are checked on both)

template <class St = Rkmk45, class Sys>
IntegratorStats run_adaptive(Sys sys, typename Sys::state_type& x, double T, IntegratorOptions o) {
  return integrate_adaptive(St{}, sys, x, 0.0, T, o);
}

IntegratorOptions tol_opts(double tol) {
  IntegratorOptions o;
  o.rtol = o.atol = tol;
  o.dt = 0.01;
  o.dt_max = 0.5;
  o.dt_min = 1e-12;
  return o;
}

/// Tolerance proportionality. The pair propagates its 5th-order solution while the controller
/// holds the 4th-order estimate of the local error near tol (per unit step in the RMS norm), so
/// the global error is ~ C tol with C of order one for a flow that neither expands nor contracts
/// strongly over the 10-150 steps taken here. Band: err / tol in [0.1, 10] for tol = 1e-4 .. 1e-10
/// (measured: (c) 1.3 .. 3.9, (b) 0.28 .. 1.6; the band leaves a factor ~3 either side). Above it
/// the controller fails to control; below it it wastes steps (a factor 10 in error is a factor
/// 10^(1/5) = 1.6 in steps). The error must also decrease monotonically as tol decreases.
/// rkmk8 is checked with its own band (see its tests).
template <class St = Rkmk45, class Sys>
void check_tolerance_sweep(const char* problem, const Sys& sys, const typename Sys::state_type& x0,
                           double T, const typename Sys::state_type& ref, double lo = 0.1,
                           double hi = 10.0, int k_first = 4, int k_last = 10) {
  double prev = std::numeric_limits<double>::infinity();
  for (int k = k_first; k <= k_last; ++k) {
    const double tol = std::pow(10.0, -k);
    auto x = x0;
    const IntegratorStats st = run_adaptive<St>(sys, x, T, tol_opts(tol));
    const double err = state_error(x, ref);
    std::printf("  %s %s tol %.0e  err %.2e  err/tol %.3g  steps %zu rejected %zu rhs %zu\n", St::name,
                problem, tol, err, err / tol, st.steps, st.rejected, st.rhs_evals);
    EXPECT_GT(err / tol, lo) << problem << " tol " << tol;
    EXPECT_LT(err / tol, hi) << problem << " tol " << tol;
    EXPECT_LT(err, prev) << problem << " tol " << tol;
    EXPECT_EQ(st.t_end, T);
    prev = err;
  }
}

TEST(Rkmk45, ToleranceProportionalityRigidBody) {
  LieState<3> x0;
  const RigidBody sys = problem_c(x0);
  check_tolerance_sweep("(c)", sys, x0, kTc, rigid_body_axisymmetric(sys.J, x0, kTc));
}

TEST(Rkmk45, ToleranceProportionalityDoubleVarp) {
  State x0;
  const DoubleVarpLoop sys = problem_b(x0);
  check_tolerance_sweep("(b)", sys, x0, kTb, reference(sys, x0, kTb, 1.5 / 1024, 1e-13));
}

/// rkmk8: tol = 1e-8 .. 1e-13, band err / tol in [0.005, 3] (measured: (c) 0.21 .. 0.31, (b) 0.015
/// .. 0.34). Looser tolerances say nothing: an order-8 step of 0.4 s already has a local error
/// below 1e-8 on these problems, so the steps are set by dt_max = 0.5 s and by the events (10-11
/// steps on (b), 13 on (c) for every tol >= 1e-7) and the error stops depending on tol. On (b)
/// the events clip many of the few steps taken, which is why its ratio drifts with tol.
TEST(Rkmk8, ToleranceProportionalityRigidBody) {
  LieState<3> x0;
  const RigidBody sys = problem_c(x0);
  check_tolerance_sweep<Rkmk8>("(c)", sys, x0, kTc, rigid_body_axisymmetric(sys.J, x0, kTc), 0.005, 3.0,
                               8, 13);
}

TEST(Rkmk8, ToleranceProportionalityDoubleVarp) {
  State x0;
  const DoubleVarpLoop sys = problem_b(x0);
  check_tolerance_sweep<Rkmk8>("(b)", sys, x0, kTb, reference(sys, x0, kTb, 1.5 / 1024, 1e-13), 0.005,
                               3.0, 8, 13);
}

template <class St>
void check_huge_initial_step_is_rejected_and_retried() {
  LieState<3> x0;
  const RigidBody sys = problem_c(x0);
  IntegratorOptions o = tol_opts(1e-8);
  o.dt = o.dt_max = 2.0;  // 2 s at ~2 rad/s: a 4 rad rotation per step, hopeless at 1e-8
  auto x = x0;
  const IntegratorStats st = run_adaptive<St>(sys, x, kTc, o);
  const double err = state_error(x, rigid_body_axisymmetric(sys.J, x0, kTc));
  std::printf("  %s huge dt: rejected %zu steps %zu err %.2e\n", St::name, st.rejected, st.steps, err);
  EXPECT_GT(st.rejected, 0u);
  EXPECT_LT(err, 10.0 * 1e-8);  // same band as the sweep: the bad start does not spoil the result
  // Counter consistency (no events, no after_step): one initial evaluation, then the new ones of
  // each attempt (FSAL: 6 for rkmk45, 12 for rkmk8).
  EXPECT_EQ(st.rhs_evals, 1 + St::new_evals_per_step * (st.steps + st.rejected));
}

TEST(Rkmk45, HugeInitialStepIsRejectedAndRetried) {
  check_huge_initial_step_is_rejected_and_retried<Rkmk45>();
}
TEST(Rkmk8, HugeInitialStepIsRejectedAndRetried) { check_huge_initial_step_is_rejected_and_retried<Rkmk8>(); }

template <class St>
void check_steps_exactly_onto_event_times() {
  State x0;
  DoubleVarpLoop sys = problem_b(x0);
  std::vector<double> times;
  auto obs = [&](double t, const State&) {
    times.push_back(t);
    return true;
  };
  IntegratorOptions o = tol_opts(1e-6);
  o.dt = 0.2;  // larger than the gaps, so that events must clip steps
  const IntegratorStats st = integrate_adaptive(St{}, sys, x0, 0.0, kTb, o, obs);
  ASSERT_FALSE(times.empty());
  EXPECT_EQ(times.front(), 0.0);
  EXPECT_EQ(times.back(), kTb);
  EXPECT_EQ(st.t_end, kTb);
  for (const Impulse& i : sys.impulses) {
    for (double te : {i.t_hit, i.t_hit + i.duration}) {  // the times next_event returns
      EXPECT_NE(std::find(times.begin(), times.end(), te), times.end())
          << "event " << te << " missed";
    }
  }
  EXPECT_TRUE(std::is_sorted(times.begin(), times.end()));
  EXPECT_EQ(std::adjacent_find(times.begin(), times.end()), times.end());  // strictly increasing
}

TEST(Rkmk45, StepsExactlyOntoEventTimes) { check_steps_exactly_onto_event_times<Rkmk45>(); }
TEST(Rkmk8, StepsExactlyOntoEventTimes) { check_steps_exactly_onto_event_times<Rkmk8>(); }

TEST(Rkmk45, ObserverCanStop) {
  LieState<3> x0;
  const RigidBody sys = problem_c(x0);
  int calls = 0;
  auto x = x0;
  RigidBody s = sys;
  const IntegratorStats st =
      integrate_adaptive(Rkmk45{}, s, x, 0.0, kTc, tol_opts(1e-8),
                         [&](double, const LieState<3>&) { return ++calls < 5; });
  EXPECT_TRUE(st.stopped);
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(st.steps, 4u);
  EXPECT_LT(st.t_end, kTc);
}

/// x' = a with a switching from +1 to -1 by after_step once x >= 1 (a discrete update that
/// changes the field, like a target shift on approach). The exact continuation after the switch
/// at the accepted time t_s is x(t) = x(t_s) - (t - t_s). If the driver reused the FSAL value from
/// before the switch, the first stage of the next step would carry a = +1 and the 5th-order update
/// would be off by 2 b_1 h = 0.18 h (the error estimate sees only 2 (b_1 - bhat_1) h = 0.002 h and
/// accepts it); rkmk8's update would be off by 2 b_1 h = 0.11 h.
struct SwitchingDrift {
  using state_type = LieState<1>;
  using deriv_type = LieTangent<1>;
  double a = 1.0;
  double t_switch = -1.0, x_switch = 0.0;
  void operator()(const state_type&, double, deriv_type& d) const {
    d.xi.setZero();
    d.x[0] = a;
  }
  bool after_step(double t, const state_type& s) {
    if (a > 0.0 && s.x[0] >= 1.0) {
      a = -1.0;
      t_switch = t;
      x_switch = s.x[0];
      return true;
    }
    return false;
  }
};

template <class St>
void check_after_step_restarts_fsal() {
  SwitchingDrift sys;
  LieState<1> x;
  IntegratorOptions o = tol_opts(1e-8);
  o.dt = 0.3;
  const IntegratorStats st = integrate_adaptive(St{}, sys, x, 0.0, 3.0, o);
  ASSERT_GT(sys.t_switch, 0.0);
  EXPECT_NEAR(x.x[0], sys.x_switch - (3.0 - sys.t_switch), 1e-12);
  // One extra evaluation for the restart.
  EXPECT_EQ(st.rhs_evals, 2 + St::new_evals_per_step * (st.steps + st.rejected));
}

TEST(Rkmk45, AfterStepRestartsFsal) { check_after_step_restarts_fsal<Rkmk45>(); }
TEST(Rkmk8, AfterStepRestartsFsal) { check_after_step_restarts_fsal<Rkmk8>(); }

/// Riccati blow-up x' = x^2, x(0) = 1: x = 1 / (1 - t). The controller must shrink the step as
/// t -> 1 and give up (not hang) once the step falls below dt_min, saying when.
struct Riccati {
  using state_type = LieState<1>;
  using deriv_type = LieTangent<1>;
  void operator()(const state_type& s, double, deriv_type& d) const {
    d.xi.setZero();
    d.x[0] = s.x[0] * s.x[0];
  }
};

TEST(Rkmk45, StepBelowDtMinThrowsWithTime) {
  {
    Riccati sys;
    LieState<1> x;
    x.x[0] = 1.0;
    IntegratorOptions o = tol_opts(1e-8);
    o.dt_min = 1e-6;
    try {
      integrate_adaptive(Rkmk45{}, sys, x, 0.0, 2.0, o);
      ADD_FAILURE() << "no IntegratorFailure";
    } catch (const IntegratorFailure& e) {
      std::printf("  blow-up: %s\n", e.what());
      EXPECT_GT(e.t, 0.99);
      EXPECT_LT(e.t, 1.0);
      const std::string msg = e.what();
      EXPECT_NE(msg.find("t = " + detail::fmt_num(e.t)), std::string::npos) << msg;
      EXPECT_NE(msg.find("dt_min"), std::string::npos) << msg;
    }
  }
  {
    // dt_min far too large for the tolerance on the double-VARP loop.
    State x0;
    const DoubleVarpLoop sys = problem_b(x0);
    IntegratorOptions o = tol_opts(1e-13);
    o.dt = o.dt_min = 0.05;
    auto x = x0;
    EXPECT_THROW(run_adaptive(sys, x, kTb, o), IntegratorFailure);
  }
}

TEST(Rkmk45, RegisteredAndRunsThroughRegistry) {
  for (const char* n : {"rkmk2", "rkmk4", "cf4", "cg3", "rkmk45", "rkmk8-fixed", "rkmk8"})
    EXPECT_NE(std::find(scheme_names().begin(), scheme_names().end(), n), scheme_names().end())
        << n;
  LieState<3> x0;
  RigidBody sys = problem_c(x0);
  const auto ref = rigid_body_axisymmetric(sys.J, x0, kTc);
  IntegratorOptions o = tol_opts(1e-9);
  for (const char* n : {"rkmk2", "rkmk4", "cf4", "cg3", "rkmk45", "rkmk8-fixed", "rkmk8"}) {
    auto x = x0;
    o.dt = 0.001;
    std::size_t seen = 0;
    const IntegratorStats st = run_scheme(n, sys, x, 0.0, kTc, o, [&](double, const LieState<3>&) {
      ++seen;
      return true;
    });
    EXPECT_EQ(seen, st.steps + 1) << n;  // t0 and every accepted step
    EXPECT_LT(state_error(x, ref), 1e-5) << n;
  }
}

// ---------------------------------------------------------------------------------------------
// Group structure: R stays on SO(3) to round-off over 1e5 steps.

/// Max of ||R^T R - I||_F over `steps` steps of dt on the rigid body of (c), its initial rate
/// scaled by w_scale.
template <class St>
double max_defect_fixed(std::size_t steps, double dt, double w_scale = 1.0) {
  LieState<3> x;
  RigidBody sys = problem_c(x);
  x.x *= w_scale;
  St st;
  double worst = 0.0;
  integrate_const(st, sys, x, 0.0, static_cast<double>(steps) * dt, dt,
                  [&](double, const LieState<3>& y) {
                    worst = std::max(worst, so3::orthogonality_defect(y.R));
                    return true;
                  });
  return worst;
}

/// Bound 1e-12 over 1e5 steps: each step right-multiplies R by Exp factors (in the increment form
/// of rkmk.hpp, detail::compose_exp), each orthogonal to ~1 u, and 1e5 roundings accumulate like a
/// random walk (measured 3e-14 .. 5e-14; with the plain product R * Exp(psi) the defects of
/// successive, nearly equal factors add coherently and rkmk4 reaches 2.4e-12 here).
/// lie-euler is run on the same body with its rate scaled by 1/4: on the full-rate body explicit
/// Euler's precession is unstable (|W| grows by exp(c^2 h^2 n / 2) ~ 400 over the 1e5 steps, so
/// that the per-step rotation reaches radians) and its defect reaches 1.1e-12 for that reason.
/// Negative control: euler-embedded's additive update drifts by ~k h^2 |W|^2 (> 1e-3 after 1e3
/// steps).
TEST(LieSchemes, GroupStructurePreservedOver1e5Steps) {
  const std::size_t n = 100000;
  const double dt = 0.01;
  const double d_le = max_defect_fixed<LieEuler>(n, dt, 0.25);
  const double d_r2 = max_defect_fixed<Rkmk2>(n, dt);
  const double d_cg = max_defect_fixed<Cg3>(n, dt);
  const double d_r4 = max_defect_fixed<Rkmk4>(n, dt);
  const double d_cf = max_defect_fixed<Cf4>(n, dt);
  const double d_r5 = max_defect_fixed<Rkmk5Fixed>(n, dt);
  const double d_r8 = max_defect_fixed<Rkmk8Fixed>(n, dt);
  std::printf(
      "  max ||R^T R - I||: lie-euler (W/4) %.2e rkmk2 %.2e cg3 %.2e rkmk4 %.2e cf4 %.2e rkmk5 %.2e "
      "rkmk8 %.2e\n",
      d_le, d_r2, d_cg, d_r4, d_cf, d_r5, d_r8);
  EXPECT_LT(d_le, 1e-12);
  EXPECT_LT(d_r2, 1e-12);
  EXPECT_LT(d_cg, 1e-12);
  EXPECT_LT(d_r4, 1e-12);
  EXPECT_LT(d_cf, 1e-12);
  EXPECT_LT(d_r5, 1e-12);
  EXPECT_LT(d_r8, 1e-12);
  // Adaptive: dt_max = 0.01 forces >= 1e5 accepted steps over 1000 s.
  auto adaptive = [&]<class St>(St stepper) {
    LieState<3> x;
    RigidBody sys = problem_c(x);
    IntegratorOptions o = tol_opts(1e-6);
    o.dt = o.dt_max = dt;
    double worst = 0.0;
    const IntegratorStats st =
        integrate_adaptive(stepper, sys, x, 0.0, 1000.0, o, [&](double, const LieState<3>& y) {
          worst = std::max(worst, so3::orthogonality_defect(y.R));
          return true;
        });
    std::printf("  %s: %zu steps, max defect %.2e\n", St::name, st.steps, worst);
    EXPECT_GE(st.steps, n) << St::name;
    EXPECT_LT(worst, 1e-12) << St::name;
  };
  adaptive(Rkmk45{});
  adaptive(Rkmk8{});
  // Negative control: the property can fail.
  EXPECT_GT(max_defect_fixed<EulerEmbedded>(1000, dt), 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Invariants of the SO(3)-VARP with alpha = 0: Edot = -2 mu |W|^2.

struct EnergyRun {
  double max_increase = -std::numeric_limits<double>::infinity();  // max_k E_{k+1} - E_k
  double max_balance = 0.0;  // max_k |E_{k+1} - E_k + Q_k|, Q_k the step's dissipation
  double residual = 0.0;     // E(T) - E(0) + sum_k Q_k
};

/// From rest at R0 = Exp(1.0, -0.5, 0.3) (W0 = 0, so the exact decrease -2 mu |W|^2 h vanishes at
/// t = 0 and a scheme's local energy error is not masked by the dissipation during the first steps;
/// along the 2 s every distance to an attitude stays in [0.66, 1.6] rad, away from the cones).
/// The dissipation of a step, Q_k = int 2 mu |W|^2 dt over [t_k, t_k+1], is the Hermite
/// (end-corrected trapezoid) rule h/2 (f_k + f_k+1) - h^2/12 (f'_k+1 - f'_k), f = 2 mu |W|^2,
/// f' = 4 mu W.Wdot from the field: exact for cubics, error h^5 f^(4)/720 per step, so that the
/// balance measures the scheme's own local energy error up to O(h^5). Summed, the interior f' terms
/// telescope: the composite trapezoid with the Euler-Maclaurin end correction (global O(h^4)).
template <class St>
EnergyRun energy_run(double h) {
  LieState<3> x0;
  So3VarpLoop sys = problem_a(x0);
  x0.R = so3::Exp(Vec3(1.0, -0.5, 0.3));
  x0.x.setZero();
  const double mu = sys.params.mu;
  auto f = [&](const LieState<3>& y) { return 2.0 * mu * y.x.squaredNorm(); };
  auto fdot = [&](const LieState<3>& y) {
    LieTangent<3> d;
    sys(y, 0.0, d);
    return 4.0 * mu * y.x.dot(d.x);
  };
  EnergyRun r;
  LieState<3> prev = x0;
  double E_prev = sys.energy(x0), f_prev = f(x0), fd_prev = fdot(x0), Q = 0.0;
  St st;
  auto x = x0;
  integrate_const(st, sys, x, 0.0, kTa, h, [&](double t, const LieState<3>& y) {
    if (t == 0.0) return true;
    const double E = sys.energy(y), fk = f(y), fdk = fdot(y);
    const double Qk = 0.5 * h * (f_prev + fk) - h * h / 12.0 * (fdk - fd_prev);
    r.max_increase = std::max(r.max_increase, E - E_prev);
    r.max_balance = std::max(r.max_balance, std::abs(E - E_prev + Qk));
    Q += Qk;
    E_prev = E;
    f_prev = fk;
    fd_prev = fdk;
    prev = y;
    return true;
  });
  r.residual = sys.energy(prev) - sys.energy(x0) + Q;
  return r;
}

/// For each scheme of order p at h = 1/50 s and h/2:
///  - E never increases by more than C_inc h^(p+1) in a step (the brief's check);
///  - the step's energy change matches its dissipation, |dE_k + Q_k| <= C_bal h^min(p+1, 5);
///  - the global residual |E(T) - E(0) + Q| shrinks at the order min(p, 4) (quadrature: h^4):
///    by at least 2^min(p,4) / 2 when h halves, and is <= C_glob h^min(p,4).
/// The constants are ~3x the measured values (printed: lie-euler 0.13 / 0.18 / 0.26, rkmk2
/// - / 0.044 / 0.042, cg3 - / 0.017 / 0.013, rkmk4 - / 0.0018 / 0.0016, rkmk5 - / 0.00098 /
/// 0.0011, the last two limited by the quadrature's h^5 and h^4; "-": E decreases in every step).
/// A scheme one order short would exceed them by 1/h = 50 and fail the halving ratio.
template <class St>
void check_energy(double C_inc, double C_bal, double C_glob) {
  constexpr int p = St::order;
  const int q = std::min(p, 4), pl = std::min(p + 1, 5);
  const double h1 = 1.0 / 50, h2 = 1.0 / 100;
  const EnergyRun r1 = energy_run<St>(h1), r2 = energy_run<St>(h2);
  std::printf(
      "  %-12s dE+/h^(p+1) %.3g, %.3g  bal/h^%d %.3g, %.3g  resid/h^%d %.3g, %.3g (ratio %.1f)\n",
      St::name, r1.max_increase / std::pow(h1, p + 1), r2.max_increase / std::pow(h2, p + 1), pl,
      r1.max_balance / std::pow(h1, pl), r2.max_balance / std::pow(h2, pl), q,
      r1.residual / std::pow(h1, q), r2.residual / std::pow(h2, q), r1.residual / r2.residual);
  for (const auto& [r, h] : {std::pair{r1, h1}, std::pair{r2, h2}}) {
    EXPECT_LE(r.max_increase, C_inc * std::pow(h, p + 1)) << St::name << " h " << h;
    EXPECT_LE(r.max_balance, C_bal * std::pow(h, pl)) << St::name << " h " << h;
    EXPECT_LE(std::abs(r.residual), C_glob * std::pow(h, q)) << St::name << " h " << h;
  }
  EXPECT_GE(std::abs(r1.residual / r2.residual), std::pow(2.0, q) / 2) << St::name;
}

TEST(LieSchemes, So3VarpEnergyDissipationMatchesFlow) {
  check_energy<LieEuler>(0.4, 0.5, 0.8);
  check_energy<Rkmk2>(0.4, 0.15, 0.15);
  check_energy<Cg3>(0.4, 0.05, 0.04);
  check_energy<Rkmk4>(0.4, 0.006, 0.005);
  check_energy<Cf4>(0.4, 0.006, 0.005);
  check_energy<Rkmk5Fixed>(0.4, 0.003, 0.004);
  check_energy<Rkmk8Fixed>(0.4, 0.003, 0.004);
}

}  // namespace
