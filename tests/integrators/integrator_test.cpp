// Properties of the integrator layer (integrators/include/varp/integrators/{stepper, lie_euler,
// integrate}.hpp): Lie-Euler stays on SO(3) and converges with order 1, the naive embedded Euler
// leaves SO(3), and the fixed-step driver steps exactly onto events, keeps time as t0 + i h, stops
// when asked and rejects invalid steps. Also: the hand-written baseline of BM_Step computes the
// same thing as LieEuler on DoubleVarpLoop.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "../../bench/handwritten_step.hpp"
#include "varp/loops/double_varp_loop.hpp"
#include "varp/integrators/integrate_const.hpp"
#include "varp/integrators/steppers/lie_euler.hpp"
#include "varp/integrators/concepts.hpp"
#include "varp/lie/so3.hpp"

namespace {

using namespace varp;

// ----------------------------------------------------------------------------------------------
// Problems.

/// The brief's closed loop: default gains and vehicle, tau2 as printed (world frame), target 4 m
/// away horizontally, start at the origin at rest with yaw 0.3 rad and body rate (0.2, -0.1, 0.3).
DoubleVarpLoop brief_loop() {
  DoubleVarpLoop sys;
  sys.targets.points = {Vec3(4.0, 0.0, 0.0)};
  return sys;
}
State brief_initial_state() {
  State s;
  s.R = so3::Exp(0.3 * Vec3::UnitZ());
  W(s) = Vec3(0.2, -0.1, 0.3);
  return s;
}

/// A closed loop that keeps rotating for its whole run: the target jumps every 10 s between points
/// on a circle of radius 4 m (angle step 2 rad) and heights +-0.5 m, so the attitude keeps tilting
/// toward new targets (the fixed-target loop stops rotating after ~30 s).
DoubleVarpLoop shifting_loop(double tf) {
  DoubleVarpLoop sys;
  sys.targets.mode = TargetMode::timed;
  sys.targets.points.clear();
  const int n = static_cast<int>(tf / 10.0);
  for (int i = 0; i <= n; ++i) {
    sys.targets.points.emplace_back(4.0 * std::cos(2.0 * i), 4.0 * std::sin(2.0 * i),
                                    i % 2 ? 0.5 : -0.5);
    if (i > 0) sys.targets.switch_times.push_back(10.0 * i);
  }
  return sys;
}

/// Error metric of the convergence study: |Log(R_ref^T R)| + |x - x_ref|.
double state_error(const State& s, const State& ref) {
  return so3::Log(ref.R.transpose() * s.R).norm() + (s.x - ref.x).norm();
}

/// Classical RK4 on the group in Munthe-Kaas form (RKMK4): R = R0 Exp(Theta), with
/// Theta' = dexp_inv(Theta, xi(R0 Exp(Theta), x)). Order 4: the test-local reference solution.
struct ReferenceRkmk4 {
  static constexpr int order = 4;
  static constexpr int stages = 4;
  template <class Sys>
  void do_step(const Sys& sys, typename Sys::state_type& s, double t, double h) {
    using S = typename Sys::state_type;
    using D = typename Sys::deriv_type;
    auto stage = [&](const Vec3& Theta, const decltype(s.x)& x, double ts, Vec3& K, auto& L) {
      S y;
      y.R = s.R * so3::Exp(Theta);
      y.x = x;
      D d;
      sys(y, ts, d);
      K = so3::dexp_inv(Theta, d.xi);
      L = d.x;
    };
    using X = decltype(s.x);
    Vec3 K1, K2, K3, K4;
    X L1, L2, L3, L4;
    stage(Vec3::Zero(), s.x, t, K1, L1);
    stage(0.5 * h * K1, X(s.x + 0.5 * h * L1), t + 0.5 * h, K2, L2);
    stage(0.5 * h * K2, X(s.x + 0.5 * h * L2), t + 0.5 * h, K3, L3);
    stage(h * K3, X(s.x + h * L3), t + h, K4, L4);
    s.R = s.R * so3::Exp(h / 6.0 * (K1 + 2.0 * K2 + 2.0 * K3 + K4));
    s.x += h / 6.0 * (L1 + 2.0 * L2 + 2.0 * L3 + L4);
  }
};

// ----------------------------------------------------------------------------------------------
// Staying on SO(3).

/// Integrates with `Stepper` for n steps of dt; returns the max orthogonality defect seen, the
/// defect at the given checkpoints (step counts), and the accumulated rotation sum h |xi|.
struct DefectRun {
  double max_defect = 0.0;
  std::vector<double> at_checkpoints;
  double rotation = 0.0;
};
template <class Stepper>
DefectRun run_defect(DoubleVarpLoop sys, State s, double dt, std::size_t n,
                     const std::vector<std::size_t>& checkpoints) {
  Stepper st;
  DefectRun out;
  std::size_t k = 0;
  auto obs = [&](double t, const State& x) {
    const double d = so3::orthogonality_defect(x.R);
    out.max_defect = std::max(out.max_defect, d);
    if (std::find(checkpoints.begin(), checkpoints.end(), k) != checkpoints.end())
      out.at_checkpoints.push_back(d);
    StateDot dd;
    sys(x, t, dd);
    out.rotation += dt * dd.xi.norm();
    ++k;
    return true;
  };
  const IntegrateResult r = integrate_const(st, sys, s, 0.0, dt * static_cast<double>(n), dt, obs);
  EXPECT_EQ(r.steps, n);
  return out;
}

// Lie-Euler updates R only through R Exp(h xi), a product of rotations: the defect ||R^T R - I||_F
// is round-off only, a few u per step accumulated as a random walk (measured 1.2e-13 after 1e5
// steps, growing mostly while the drone rotates); 1e-12 is the requirement. The problem is the
// brief's; the test checks that it does rotate (accumulated angle sum h |xi| ~ 2 rad, > 1 rad),
// else the property would be vacuous.
TEST(LieEuler, StaysOnSO3Over1e5StepsOfTheClosedLoop) {
  const DefectRun r = run_defect<LieEuler>(brief_loop(), brief_initial_state(), 0.01, 100000, {});
  EXPECT_GT(r.rotation, 1.0);
  EXPECT_LE(r.max_defect, 1e-12);
}

// Same on the shifting-target loop, which keeps rotating for all 1e5 steps (accumulated angle
// ~10.6 rad; measured defect 1.25e-13).
TEST(LieEuler, StaysOnSO3Over1e5StepsWhileRotatingThroughout) {
  const double dt = 0.01;
  const DefectRun r =
      run_defect<LieEuler>(shifting_loop(1000.0), brief_initial_state(), dt, 100000, {});
  EXPECT_GT(r.rotation, 8.0);
  EXPECT_LE(r.max_defect, 1e-12);
}

// The naive embedded Euler of eq. (58), R + h R [[xi]], multiplies R^T R by I - h^2 [[xi]]^2 each
// step: the defect grows by ~h^2 |xi|^2 per step while the drone rotates. On the brief's problem
// it exceeds 1e-6 within 10 steps (measured 1.5e-4, 1.5e-3, 6.7e-3 after 10, 100, 1000 steps) and
// grows strictly between these checkpoints (it saturates once the rotation has died out).
TEST(EulerEmbedded, LeavesSO3WithDefectGrowingWhileRotating) {
  const DefectRun r =
      run_defect<EulerEmbedded>(brief_loop(), brief_initial_state(), 0.01, 1000, {10, 100, 1000});
  ASSERT_EQ(r.at_checkpoints.size(), 3u);
  EXPECT_GT(r.at_checkpoints[0], 1e-6);
  EXPECT_GT(r.at_checkpoints[1], r.at_checkpoints[0]);
  EXPECT_GT(r.at_checkpoints[2], r.at_checkpoints[1]);
  EXPECT_GT(r.at_checkpoints[2], 1e-3);
}

// ... and on the problem that keeps rotating, it keeps growing over the whole 1e5 steps
// (measured 6.7e-3, 6.9e-3, 7.9e-3 after 1e3, 1e4, 1e5 steps), while Lie-Euler's stays < 1e-12.
TEST(EulerEmbedded, DefectKeepsGrowingOnARotatingProblem) {
  const DefectRun r = run_defect<EulerEmbedded>(shifting_loop(1000.0), brief_initial_state(),
                                                0.01, 100000, {1000, 10000, 100000});
  ASSERT_EQ(r.at_checkpoints.size(), 3u);
  EXPECT_GT(r.at_checkpoints[0], 1e-6);
  EXPECT_GT(r.at_checkpoints[1], r.at_checkpoints[0]);
  EXPECT_GT(r.at_checkpoints[2], r.at_checkpoints[1]);
}

// ----------------------------------------------------------------------------------------------
// Order of convergence.

// Lie-Euler is first order: on the brief's closed loop over [0, 2] s, the errors at dt = 0.01,
// 0.005, 0.0025, 0.00125 against an RKMK4 reference (dt = 1e-4: error ~ C dt^4 ~ 1e-15, checked
// against dt = 2e-4 to 1e-12 (measured 1.7e-14), far below Lie-Euler's 3e-3..2.4e-2) halve with dt:
// successive ratios in [1.8, 2.2] (measured 2.02, 2.01, 2.00) and the least-squares slope of
// log(error) against log(dt) within 0.2 of 1 (measured 1.008). (A second-order scheme would give ratios
// ~4, a scheme with an O(1) consistency error ratios ~1.)
TEST(LieEuler, ErrorHalvesWithStepSize) {
  const DoubleVarpLoop sys = brief_loop();
  const double tf = 2.0;
  State ref = brief_initial_state();
  {
    ReferenceRkmk4 rk;
    DoubleVarpLoop s = sys;
    integrate_const(rk, s, ref, 0.0, tf, 1e-4);
  }
  // the reference itself is converged: halving its step changes it by far less than the errors
  State ref2 = brief_initial_state();
  {
    ReferenceRkmk4 rk;
    DoubleVarpLoop s = sys;
    integrate_const(rk, s, ref2, 0.0, tf, 2e-4);
  }
  EXPECT_LE(state_error(ref2, ref), 1e-12);

  std::vector<double> dts = {0.01, 0.005, 0.0025, 0.00125}, errs;
  for (double dt : dts) {
    State s = brief_initial_state();
    LieEuler le;
    DoubleVarpLoop sy = sys;
    integrate_const(le, sy, s, 0.0, tf, dt);
    errs.push_back(state_error(s, ref));
  }
  for (std::size_t i = 1; i < errs.size(); ++i) {
    const double ratio = errs[i - 1] / errs[i];
    EXPECT_GE(ratio, 1.8) << "dt " << dts[i - 1] << " -> " << dts[i];
    EXPECT_LE(ratio, 2.2) << "dt " << dts[i - 1] << " -> " << dts[i];
  }
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < dts.size(); ++i) mx += std::log(dts[i]), my += std::log(errs[i]);
  mx /= static_cast<double>(dts.size());
  my /= static_cast<double>(dts.size());
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < dts.size(); ++i) {
    sxy += (std::log(dts[i]) - mx) * (std::log(errs[i]) - my);
    sxx += (std::log(dts[i]) - mx) * (std::log(dts[i]) - mx);
  }
  EXPECT_NEAR(sxy / sxx, 1.0, 0.2);
}

// The reference scheme is what it claims (else the test above proves nothing): RKMK4 errors
// against a finer RKMK4 drop by ~16 per halving (ratio in [12, 20]; measured 15.9, 16.0) at
// dt = 0.04, 0.02, 0.01.
TEST(Rkmk4Reference, IsFourthOrder) {
  const DoubleVarpLoop sys = brief_loop();
  auto solve = [&](double dt) {
    State s = brief_initial_state();
    ReferenceRkmk4 rk;
    DoubleVarpLoop sy = sys;
    integrate_const(rk, sy, s, 0.0, 2.0, dt);
    return s;
  };
  const State ref = solve(1e-4);
  const double e1 = state_error(solve(0.04), ref), e2 = state_error(solve(0.02), ref),
               e3 = state_error(solve(0.01), ref);
  EXPECT_GE(e1 / e2, 12.0);
  EXPECT_LE(e1 / e2, 20.0);
  EXPECT_GE(e2 / e3, 12.0);
  EXPECT_LE(e2 / e3, 20.0);
}

// ----------------------------------------------------------------------------------------------
// The fixed-step driver.

/// A system on SO(3) x R with xdot = 1, no rotation, and time-scheduled events at fixed times.
struct EventSystem {
  using state_type = LieState<1>;
  using deriv_type = LieTangent<1>;
  std::vector<double> events;
  void operator()(const state_type&, double, deriv_type& d) const {
    d.xi.setZero();
    d.x.setConstant(1.0);
  }
  double next_event(double t) const {
    for (double e : events)
      if (e > t) return e;
    return std::numeric_limits<double>::infinity();
  }
};

/// The same without next_event / after_step (the driver's optional members).
struct PlainSystem {
  using state_type = LieState<1>;
  using deriv_type = LieTangent<1>;
  void operator()(const state_type&, double, deriv_type& d) const {
    d.xi.setZero();
    d.x.setConstant(1.0);
  }
};

/// A stepper that records the (t, h) it is asked for and changes nothing.
struct RecordingStepper {
  static constexpr int order = 1;
  static constexpr int stages = 0;
  std::vector<double> t, h;
  template <class Sys>
  void do_step(const Sys&, typename Sys::state_type&, double t0, double step) {
    t.push_back(t0);
    h.push_back(step);
  }
};

// Events not on the dt grid are stepped onto exactly: every event time is one of the observed
// times (== , not near), no step exceeds dt, each step starts where the previous ended, and the
// last observed time is tf exactly.
TEST(IntegrateConst, StepsExactlyOntoOffGridEvents) {
  EventSystem sys;
  sys.events = {0.123, 0.5, 0.77777, 1.3, 1.30001, 2.0 / 3.0 + 1.0};
  std::sort(sys.events.begin(), sys.events.end());
  const double dt = 0.1, tf = 2.05;
  RecordingStepper st;
  std::vector<double> seen;
  LieState<1> x;
  const IntegrateResult r = integrate_const(st, sys, x, 0.0, tf, dt, [&](double t, const auto&) {
    seen.push_back(t);
    return true;
  });
  for (double e : sys.events)
    EXPECT_NE(std::find(seen.begin(), seen.end(), e), seen.end()) << "event " << e << " missed";
  for (double h : st.h) EXPECT_LE(h, dt);
  ASSERT_EQ(st.t.size() + 1, seen.size());
  for (std::size_t i = 0; i < st.t.size(); ++i) {
    EXPECT_EQ(st.t[i], seen[i]);
    EXPECT_EQ(st.t[i] + st.h[i], seen[i + 1]);  // the step ends on the next observed time
  }
  EXPECT_EQ(seen.front(), 0.0);
  EXPECT_EQ(seen.back(), tf);
  EXPECT_EQ(r.t_end, tf);
  EXPECT_EQ(r.steps, st.t.size());
  EXPECT_FALSE(r.stopped);
  // observed times strictly increase
  EXPECT_TRUE(std::adjacent_find(seen.begin(), seen.end(), std::greater_equal<double>()) ==
              seen.end());
}

// Each smooth segment uses the fewest equal steps <= dt: a span that is a multiple of dt up to
// round-off does not get an extra sliver step (1.1 / 0.1 = 11.000000000000002 in double).
TEST(IntegrateConst, SpanThatIsAMultipleOfDtUpToRoundOffTakesNoExtraStep) {
  PlainSystem sys;
  RecordingStepper st;
  LieState<1> x;
  EXPECT_EQ(integrate_const(st, sys, x, 0.0, 1.1, 0.1).steps, 11u);
  EXPECT_EQ(integrate_const(st, sys, x, 0.0, 0.3, 0.1).steps, 3u);
  EXPECT_EQ(integrate_const(st, sys, x, 0.0, 0.31, 0.1).steps, 4u);
}

// The observer returning false stops the integration at once: no further step, result.stopped,
// and t_end is the time of the state the observer refused. Refusing t0 takes no step at all.
TEST(IntegrateConst, ObserverReturningFalseStops) {
  EventSystem sys;
  sys.events = {0.25};
  RecordingStepper st;
  LieState<1> x;
  int calls = 0;
  double last = -1.0;
  const IntegrateResult r = integrate_const(st, sys, x, 0.0, 10.0, 0.1, [&](double t, const auto&) {
    ++calls;
    last = t;
    return t < 0.5;
  });
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.t_end, last);
  EXPECT_GE(last, 0.5);
  EXPECT_LT(last, 0.5 + 0.1);
  EXPECT_EQ(r.steps, st.t.size());
  EXPECT_EQ(static_cast<std::size_t>(calls), st.t.size() + 1);

  RecordingStepper st0;
  const IntegrateResult r0 =
      integrate_const(st0, sys, x, 0.0, 10.0, 0.1, [](double, const auto&) { return false; });
  EXPECT_TRUE(r0.stopped);
  EXPECT_EQ(r0.steps, 0u);
  EXPECT_TRUE(st0.t.empty());
  EXPECT_EQ(r0.t_end, 0.0);
}

// Time is t0 + i h, never accumulated: 1e6 steps of dt = 0.1 from t0 = 0.3 end at tf exactly, and
// the i-th observed time is t0 + i h exactly (h = (tf - t0) / n). Summing t += h instead drifts by
// ~1e6 ulps of 1e5 (~1e-5), which == would catch.
TEST(IntegrateConst, TimeIsT0PlusIHNotAccumulated) {
  PlainSystem sys;
  RecordingStepper st;
  LieState<1> x;
  const double t0 = 0.3, tf = t0 + 1e5, dt = 0.1;
  std::vector<double> seen;
  seen.reserve(1000001);
  const IntegrateResult r = integrate_const(st, sys, x, t0, tf, dt, [&](double t, const auto&) {
    seen.push_back(t);
    return true;
  });
  ASSERT_EQ(r.steps, 1000000u);
  const double h = (tf - t0) / 1e6;
  EXPECT_EQ(r.t_end, tf);
  EXPECT_EQ(seen.back(), tf);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i + 1 < seen.size(); ++i)
    if (seen[i] != t0 + static_cast<double>(i) * h) ++mismatches;
  EXPECT_EQ(mismatches, 0u);
  double acc = t0;  // what accumulation would give
  for (std::size_t i = 0; i < 1000000; ++i) acc += h;
  EXPECT_NE(acc, tf);  // the property is not vacuous for these numbers
}

// Invalid steps are rejected before anything happens: dt <= 0, NaN or infinite, and tf < t0.
TEST(IntegrateConst, RejectsInvalidStep) {
  PlainSystem sys;
  RecordingStepper st;
  LieState<1> x;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double dt : {0.0, -0.0, -0.1, nan, inf, -inf})
    EXPECT_THROW(integrate_const(st, sys, x, 0.0, 1.0, dt), std::invalid_argument) << "dt " << dt;
  EXPECT_THROW(integrate_const(st, sys, x, 1.0, 0.0, 0.1), std::invalid_argument);
  EXPECT_TRUE(st.t.empty());
}

// A step count that does not fit a size_t is refused with std::overflow_error before any step
// (converting it to an integer would be undefined behaviour): 2^64 ~ 1.8e19 is the bound, so 1e19
// steps fit and 2e19 do not; an infinite or NaN span does not either.
TEST(IntegrateConst, RefusesAStepCountThatDoesNotFit) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_GT(steps_for_span(1e19, 1.0), std::size_t{9'999'000'000'000'000'000u});
  for (double span : {2e19, 1e300, inf, nan})
    EXPECT_THROW(steps_for_span(span, 1.0), std::overflow_error) << "span " << span;
  PlainSystem sys;
  RecordingStepper st;
  LieState<1> x;
  EXPECT_THROW(integrate_const(st, sys, x, 0.0, 1e300, 0.01), std::overflow_error);
  EXPECT_THROW(integrate_const(st, sys, x, 0.0, inf, 0.01), std::overflow_error);
  EXPECT_TRUE(st.t.empty());
}

// ----------------------------------------------------------------------------------------------
// The benchmark baseline computes the same thing.

handwritten::Params to_handwritten(const DoubleVarpLoop& sys) {
  const VehicleParams& p = sys.vehicle;
  const Gains& g = sys.gains;
  const Vec3 qt = sys.targets.points[0];
  return {g.C1, g.l1, g.C2, g.l2, g.Ceta, g.mu, p.g, p.mass,
          {p.drag.x(), p.drag.y(), p.drag.z()}, {qt.x(), qt.y(), qt.z()}};
}
handwritten::State to_handwritten(const State& s) {
  handwritten::State h{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) h.R[3 * i + j] = s.R(i, j);
    h.W[i] = s.x[i];
    h.q[i] = s.x[3 + i];
    h.v[i] = s.x[6 + i];
  }
  return h;
}
State from_handwritten(const handwritten::State& h) {
  State s;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) s.R(i, j) = h.R[3 * i + j];
    s.x[i] = h.W[i];
    s.x[3 + i] = h.q[i];
    s.x[6 + i] = h.v[i];
  }
  return s;
}

// handwritten::step (bench/handwritten_step.hpp) and LieEuler::do_step on DoubleVarpLoop agree to
// 1e-12 (metric above) over 1000 steps of dt = 0.01 from the brief's state: the two differ only in
// operation order (per-step differences ~u, damped by the stable closed loop; measured 7e-15), so
// BM_Step compares the same computation. Any modelling difference (a sign, a factor 2 in the
// Gaussian, the body-frame tau2) would be >= 1e-6.
TEST(HandwrittenStep, AgreesWithLieEulerOnDoubleVarpLoop) {
  const DoubleVarpLoop sys = brief_loop();
  const handwritten::Params hp = to_handwritten(sys);
  State s = brief_initial_state();
  handwritten::State hs = to_handwritten(s);
  LieEuler le;
  const double dt = 0.01;
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    le.do_step(sys, s, k * dt, dt);
    handwritten::step(hp, hs, dt);
    worst = std::max(worst, state_error(from_handwritten(hs), s));
  }
  EXPECT_LE(worst, 1e-12);
  EXPECT_GT(state_error(s, brief_initial_state()), 1.0);  // the state did move
}

}  // namespace
