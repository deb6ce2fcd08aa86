// Properties of the SUNDIALS schemes (integrators/include/varp/integrators/sundials.hpp):
// cvode-bdf-quat, cvode-adams-expc, arkode-dp5-expc, arkode-v8-expc.
//  - closed form: each scheme follows the torque-free axisymmetric body to its tolerance over a
//    tolerance sweep, with the error decreasing with the tolerance, many chart switches (expc) and
//    a unit quaternion after every step (quat);
//  - discontinuities: the observer sees every impulse onset/end and timed target shift exactly,
//    and the field of the next segment never leaks into the last step before an event;
//  - two independent references (arkode-v8-expc at rtol 1e-13 and the fixed-step RKMK4) agree on a
//    20 s double-VARP flight;
//  - bad options are named, SUNDIALS failures carry the flag name and the time, nothing hangs,
//    exceptions from the system pass through unchanged, and the observer can stop the run.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "varp/loops/double_varp_loop.hpp"
#include "varp/integrators/integrate_const.hpp"
#include "varp/integrators/registry.hpp"
#include "varp/integrators/sundials/sundials.hpp"
#include "varp/loops/rigid_body.hpp"
#include "varp/lie/so3.hpp"
#include "state_error.hpp"

namespace {

using namespace varp;
namespace sd = varp::sundials;

const std::vector<std::string> kSchemes{sd::kCvodeBdfQuat, sd::kCvodeAdamsExpc, sd::kArkodeDp5Expc,
                                        sd::kArkodeV8Expc};

bool is_expc(const std::string& s) { return s != sd::kCvodeBdfQuat; }

using testing_support::state_error;

// ----------------------------------------------------------------------------------------------
// Closed form: the torque-free axisymmetric body (lib/include/varp/loops/rigid_body.hpp, docs/integrators.md).
// OS4 inertia, |W0| = 2.6 rad/s: over 5 s the body turns ~13 rad, so with psi_max = 1 the chart
// is re-centred ~13 times; the nutation rate c = P0_z (1/I3 - 1/I1) = -1.2 rad/s.

LieState<3> body_initial() {
  LieState<3> s;
  s.R = so3::Exp(Vec3(0.3, -0.2, 0.5));
  s.x = Vec3(1.5, -0.8, 2.0);
  return s;
}
constexpr double kBodyT = 5.0;

struct SweepPoint {
  double tol, err;
  IntegratorStats st;
};

// Tolerance sweep, rtol = atol = tol (every coordinate is O(1): psi, p, W in rad/s), 1e-7 to
// 1e-13. (Looser tolerances do not bind arkode-v8-expc here: its steps are then set by the chart
// switches, ~2.5 steps per chart, and the error stays at 1.3e-7 from tol 1e-5 to 1e-7.)
// Measured err/tol over the sweep:
//   cvode-bdf-quat   45 ... 620     cvode-adams-expc 15 ... 1200
//   arkode-dp5-expc  1.8 ... 5.5    arkode-v8-expc   0.32 ... 3.8
// The linear multistep methods accumulate more global error per unit of local tolerance (and more
// so at tight tolerances, where they take more steps) than the one-step pairs; BDF is meant for
// damped problems, not an undamped rotation. Each band is the measured range widened by ~10x on
// both sides. What a band rejects: a scheme whose error does not follow the tolerance (a wrong
// chart derivative, a lost chart switch or a broken projection leaves an error that does not shrink
// with tol: err/tol grows by 100x per decade of the sweep) or one that ignores it (err/tol falling
// far below 1 means the tolerance is not what limits the step).
struct Band {
  const char* scheme;
  double lo, hi;
};
const std::vector<Band> kBands{{sd::kCvodeBdfQuat, 4.0, 6e3},
                               {sd::kCvodeAdamsExpc, 1.5, 1.2e4},
                               {sd::kArkodeDp5Expc, 0.18, 55.0},
                               {sd::kArkodeV8Expc, 0.03, 40.0}};
const std::vector<double> kTols{1e-7, 1e-9, 1e-11, 1e-13};

Band band_of(const std::string& scheme) {
  for (const auto& b : kBands)
    if (scheme == b.scheme) return b;
  return {"?", 0.0, 0.0};
}

TEST(SundialsClosedForm, EverySchemeFollowsTheAxisymmetricBodyToItsTolerance) {
  RigidBody body;
  const LieState<3> s0 = body_initial();
  const LieState<3> exact = rigid_body_axisymmetric(body.J, s0, kBodyT);
  for (const auto& scheme : kSchemes) {
    SCOPED_TRACE(scheme);
    std::vector<SweepPoint> pts;
    for (double tol : kTols) {
      IntegratorOptions o;
      o.rtol = tol;
      o.atol = tol;
      o.dt = 1e-3;
      LieState<3> x = s0;
      double max_quat_defect = 0.0, max_orth = 0.0, t_last = -1.0;
      bool monotone = true;
      std::size_t n_obs = 0;
      sd::Extras ex;
      ex.raw_observer = [&](double, const double* y, int n) {
        ASSERT_EQ(n, (is_expc(scheme) ? 3 : 4) + 3);
        if (!is_expc(scheme)) {
          const double np = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3]);
          max_quat_defect = std::max(max_quat_defect, std::abs(np - 1.0));
        }
      };
      auto obs = [&](double t, const LieState<3>& s) {
        if (n_obs == 0) {
          EXPECT_EQ(t, 0.0);
        }
        monotone = monotone && t > t_last;
        t_last = t;
        ++n_obs;
        max_orth = std::max(max_orth, so3::orthogonality_defect(s.R));
        return true;
      };
      const IntegratorStats st =
          sd::integrate(sd::method_from_name(scheme), body, x, 0.0, kBodyT, o, obs, ex);
      const double err = state_error(x, exact);
      pts.push_back({tol, err, st});
      std::printf("[closed form] %-17s tol %.0e err %.2e err/tol %8.3g steps %5zu rhs %6zu rej %3zu "
                  "proj %5zu switches %2zu\n",
                  scheme.c_str(), tol, err, err / tol, st.steps, st.rhs_evals, st.rejected,
                  st.projections, st.chart_switches);
      EXPECT_TRUE(monotone);
      EXPECT_EQ(t_last, kBodyT);
      EXPECT_EQ(st.t_end, kBodyT);
      EXPECT_FALSE(st.stopped);
      EXPECT_GE(n_obs, st.steps / 2);  // every accepted step is observed (redone steps count twice)
      EXPECT_GE(st.rhs_evals, st.steps);
      // R is built through Exp / a normalised quaternion: on SO(3) to round-off (a few u per
      // entry; 1e-13 is ~500 u).
      EXPECT_LT(max_orth, 1e-13);
      if (is_expc(scheme)) {
        EXPECT_GT(st.chart_switches, 5u);  // ~13 rad of rotation at psi_max = 1
        EXPECT_EQ(st.projections, 0u);
      } else {
        EXPECT_EQ(st.chart_switches, 0u);
        // CVodeSetProjFn: every step ends projected, |p| = 1 to round-off (1e-12 >> u, and far
        // below the unprojected drift of a BDF step, ~tol per step).
        EXPECT_LT(max_quat_defect, 1e-12);
        EXPECT_GE(st.projections, st.steps);
      }
      EXPECT_GE(err / tol, band_of(scheme).lo) << "tol " << tol;
      EXPECT_LE(err / tol, band_of(scheme).hi) << "tol " << tol;
    }
    // Error decreasing with the tolerance: each 100x tighter tolerance cuts the error by >= 5x
    // (measured: >= 12x; an error that stalls, e.g. at a chart switch, fails this).
    for (std::size_t i = 1; i < pts.size(); ++i)
      EXPECT_LT(pts[i].err * 5.0, pts[i - 1].err) << "tol " << pts[i].tol;
  }
}

// The projection is what keeps the BDF quaternion on the unit sphere. Measured over this run
// with CVodeSetProjFrequency(0) (projection off, during development): max | |p| - 1 | = 8.3e-4
// at tol 1e-4 (7.9e-7 at 1e-7, 8.9e-9 at 1e-10); with the projection: 2.2e-16 at every tolerance.
// So 1e-12 at a loose tolerance can only hold if every accepted step is projected.
TEST(SundialsClosedForm, QuaternionStaysUnitAtLooseTolerance) {
  RigidBody body;
  LieState<3> x = body_initial();
  IntegratorOptions o;
  o.rtol = 1e-4;
  o.atol = 1e-4;
  double max_defect = 0.0;
  sd::Extras ex;
  ex.raw_observer = [&](double, const double* y, int) {
    max_defect = std::max(max_defect,
                          std::abs(std::hypot(std::hypot(y[0], y[1]), std::hypot(y[2], y[3])) - 1.0));
  };
  const IntegratorStats st =
      sd::integrate(sd::Method::cvode_bdf_quat, body, x, 0.0, kBodyT, o, NullObserver{}, ex);
  EXPECT_LT(max_defect, 1e-12);
  EXPECT_GE(st.projections, st.steps);
  EXPECT_LE(st.projections, st.steps + 10 * st.rejected + 50);
}

// Why the ERK schemes re-integrate up to a chart-switch root (Extras::exact_erk_switch, default)
// instead of re-centring at ARKODE's interpolated root state: the Hermite dense output is of
// degree <= 5, so for the 8th-order pair every switch would inject an interpolation error far above
// the tolerance. Measured here (13 switches, tol 1e-13): 9.4e-14 exact vs 1.0e-8 interpolated.
TEST(SundialsClosedForm, V8NeedsTheExactChartSwitch) {
  RigidBody body;
  const LieState<3> s0 = body_initial();
  const LieState<3> exact = rigid_body_axisymmetric(body.J, s0, kBodyT);
  IntegratorOptions o;
  o.rtol = 1e-13;
  o.atol = 1e-13;
  double err[2];
  for (int k = 0; k < 2; ++k) {
    sd::Extras ex;
    ex.exact_erk_switch = k == 0;
    LieState<3> x = s0;
    const IntegratorStats st =
        sd::integrate(sd::Method::arkode_v8_expc, body, x, 0.0, kBodyT, o, NullObserver{}, ex);
    EXPECT_GT(st.chart_switches, 5u);
    err[k] = state_error(x, exact);
  }
  std::printf("[v8 switch] exact %.2e, interpolated %.2e\n", err[0], err[1]);
  EXPECT_LT(err[0], 1e-12);
  EXPECT_GT(err[1], 100.0 * err[0]);
}

// ----------------------------------------------------------------------------------------------
// Discontinuities.

/// DoubleVarpLoop with two impulses at non-grid times and a timed target shift.
DoubleVarpLoop event_loop() {
  DoubleVarpLoop sys;
  sys.targets.mode = TargetMode::timed;
  sys.targets.points = {Vec3(2.0, -1.0, 0.5), Vec3(-1.0, 1.5, 0.0)};
  sys.targets.switch_times = {3.3333333333333};
  sys.impulses = {{1.2345678901234, 0.0371, Vec3(2.5, -1.0, 3.0)},
                  {2.7182818284590, 0.0123456, Vec3(-3.0, 2.0, -1.5)}};
  return sys;
}
State event_initial() {
  State s;
  s.R = so3::Exp(Vec3(0.1, -0.2, 0.3));
  W(s) = Vec3(0.2, -0.1, 0.3);
  return s;
}

TEST(SundialsEvents, ObserverSeesEveryOnsetEndAndShiftExactly) {
  const DoubleVarpLoop proto = event_loop();
  std::vector<double> events;
  for (const auto& i : proto.impulses) {
    events.push_back(i.t_hit);
    events.push_back(i.t_hit + i.duration);  // the same double next_event returns
  }
  events.push_back(proto.targets.switch_times[0]);
  const double tf = 5.0;
  for (const auto& scheme : kSchemes) {
    SCOPED_TRACE(scheme);
    DoubleVarpLoop sys = event_loop();
    State x = event_initial();
    std::vector<double> seen;
    IntegratorOptions o;
    o.rtol = 1e-8;
    o.atol = 1e-10;
    const IntegratorStats st = run_scheme(scheme, sys, x, 0.0, tf, o, [&](double t, const State&) {
      seen.push_back(t);
      return true;
    });
    ASSERT_FALSE(seen.empty());
    EXPECT_EQ(seen.front(), 0.0);
    EXPECT_EQ(seen.back(), tf);
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_TRUE(std::adjacent_find(seen.begin(), seen.end()) == seen.end()) << "a time seen twice";
    for (double e : events)
      EXPECT_TRUE(std::find(seen.begin(), seen.end(), e) != seen.end()) << "event " << e << " not hit exactly";
    EXPECT_EQ(st.t_end, tf);
  }
}

/// xdot = 0 before t = 1, 1 from t = 1 on (right-continuous, announced by next_event): every
/// scheme integrates a piecewise-constant field exactly, provided no stage of the last step before
/// the event sees the field after it. x(1) must be exactly 0 and x(2) = 1 to round-off.
struct StepField {
  using state_type = LieState<1>;
  using deriv_type = LieTangent<1>;
  void operator()(const state_type&, double t, deriv_type& d) const {
    d.xi = Vec3(0.0, 0.0, 0.3);
    d.x[0] = t >= 1.0 ? 1.0 : 0.0;
  }
  double next_event(double t) const {
    return t < 1.0 ? 1.0 : std::numeric_limits<double>::infinity();
  }
};

TEST(SundialsEvents, NextSegmentsFieldNeverLeaksIntoTheStepBeforeAnEvent) {
  for (const auto& scheme : kSchemes) {
    SCOPED_TRACE(scheme);
    StepField sys;
    LieState<1> x;
    double x_at_1 = std::numeric_limits<double>::quiet_NaN();
    IntegratorOptions o;
    o.rtol = 1e-6;
    o.atol = 1e-8;
    o.dt = 0.3;  // a first step that would reach the event: clamped by the stop time
    run_scheme(scheme, sys, x, 0.0, 2.0, o, [&](double t, const LieState<1>& s) {
      if (t == 1.0) x_at_1 = s.x[0];
      return true;
    });
    EXPECT_EQ(x_at_1, 0.0);
    // The BDF / Adams corrector solves to ~0.1 of the local tolerance (1e-8 here), RK is exact up
    // to round-off: 1e-9 separates both from a leak (an O(h) = O(0.1) error).
    EXPECT_NEAR(x.x[0], 1.0, 1e-9);
  }
}

/// after_step returning true (the vector field changed) re-initialises the integrator: a target
/// that shifts on approach is honoured by every scheme, the flight reaches the last target.
TEST(SundialsEvents, AfterStepShiftsAreHonoured) {
  for (const auto& scheme : kSchemes) {
    SCOPED_TRACE(scheme);
    DoubleVarpLoop sys;
    sys.targets.mode = TargetMode::on_approach;
    sys.targets.points = {Vec3(0.5, 0.0, 0.0), Vec3(0.5, 0.5, 0.0), Vec3(0.0, 0.5, 0.2)};
    sys.targets.radius = 0.3;
    State x;
    IntegratorOptions o;
    int last_index = 0;
    run_scheme(scheme, sys, x, 0.0, 30.0, o, [&](double, const State&) {
      last_index = sys.targets.index;
      return true;
    });
    EXPECT_EQ(last_index, 2);
  }
}

/// A constant spin about e_z at 1 rad/s with psi_max = 1: |psi| = t - t_switch, so the chart
/// switches fall exactly on the integers, and tf = 2, 3 puts one on the final time (a root found
/// at tf must end the run, not re-initialise past it: this once failed with ARK_ILL_INPUT,
/// "tstop = 2 is behind current t = 2").
struct Spin {
  using state_type = LieState<1>;
  using deriv_type = LieTangent<1>;
  void operator()(const state_type&, double, deriv_type& d) const {
    d.xi = Vec3(0.0, 0.0, 1.0);
    d.x[0] = 1.0;
  }
};

TEST(SundialsEvents, ChartSwitchOnTheFinalTimeEndsTheRun) {
  for (const auto& scheme : kSchemes) {
    for (double tf : {1.0, 2.0, 3.0}) {
      SCOPED_TRACE(scheme + " tf " + std::to_string(tf));
      Spin sys;
      LieState<1> x;
      IntegratorOptions o;
      o.rtol = 1e-6;
      o.atol = 1e-6;
      double t_last = -1.0;
      bool monotone = true;
      const IntegratorStats st = run_scheme(scheme, sys, x, 0.0, tf, o, [&](double t, const LieState<1>&) {
        monotone = monotone && t > t_last;
        t_last = t;
        return true;
      });
      EXPECT_EQ(st.t_end, tf);
      EXPECT_EQ(t_last, tf);
      EXPECT_TRUE(monotone);
      EXPECT_NEAR(x.x[0], tf, 1e-12);
      if (is_expc(scheme)) {
        // psi' = dexp^-1(psi) e_z = e_z along the axis: every scheme integrates it exactly.
        EXPECT_NEAR(so3::angle(x.R), tf, 1e-14);
        EXPECT_GE(st.chart_switches, static_cast<std::size_t>(tf) - 1);
      } else {
        // BDF on the quaternion is only accurate to its tolerance (measured 5e-5 per rad at 1e-6).
        EXPECT_NEAR(so3::angle(x.R), tf, 1e-3);
      }
    }
  }
}

// ----------------------------------------------------------------------------------------------
// Two independent references on a 20 s double-VARP flight.

/// Test-local RKMK4 (classical RK4 in Munthe-Kaas form, right-Jacobian inverse of so3.hpp), used
/// only while "rkmk4" is not in the registry. Stage times are clamped below the next event, as the
/// stepper contract requires (the flight below has none).
struct LocalRkmk4 {
  static constexpr int order = 4;
  static constexpr int stages = 4;
  template <class Sys>
  void do_step(const Sys& sys, typename Sys::state_type& s, double t, double h) {
    using S = typename Sys::state_type;
    using D = typename Sys::deriv_type;
    using X = decltype(s.x);
    auto stage = [&](const Vec3& psi, const X& x, double ts, Vec3& K, X& L) {
      S y;
      y.R = s.R * so3::Exp(psi);
      y.x = x;
      D d;
      sys(y, ts, d);
      K = so3::right_jacobian_inv(psi) * d.xi;
      L = d.x;
    };
    Vec3 K1, K2, K3, K4;
    X L1, L2, L3, L4;
    stage(Vec3::Zero(), s.x, t, K1, L1);
    stage(0.5 * h * K1, s.x + 0.5 * h * L1, t + 0.5 * h, K2, L2);
    stage(0.5 * h * K2, s.x + 0.5 * h * L2, t + 0.5 * h, K3, L3);
    stage(h * K3, s.x + h * L3, t + h, K4, L4);
    s.R = s.R * so3::Exp(h / 6.0 * (K1 + 2.0 * K2 + 2.0 * K3 + K4));
    s.x += h / 6.0 * (L1 + 2.0 * L2 + 2.0 * L3 + L4);
  }
};

/// Default gains and vehicle, target a few metres away, tilted 0.3 rad, turning at ~0.3 rad/s.
DoubleVarpLoop flight_loop() {
  DoubleVarpLoop sys;
  sys.targets.points = {Vec3(3.0, -2.0, 1.0)};
  return sys;
}
State flight_initial() {
  State s;
  s.R = so3::Exp(0.3 * Vec3(0.6, 0.8, 0.0)) * so3::Exp(0.2 * Vec3::UnitZ());
  W(s) = Vec3(0.2, -0.15, 0.15);
  return s;
}

bool registered(const std::string& name) {
  const auto& n = scheme_names();
  return std::find(n.begin(), n.end(), name) != n.end();
}

TEST(SundialsReference, ArkodeV8AndRkmk4AgreeOnA20sFlight) {
  const double tf = 20.0;
  DoubleVarpLoop sys_a = flight_loop();
  State a = flight_initial();
  IntegratorOptions oa;
  oa.rtol = 1e-13;
  oa.atol = 1e-14;
  const IntegratorStats sa = run_scheme(sd::kArkodeV8Expc, sys_a, a, 0.0, tf, oa, NullObserver{});

  DoubleVarpLoop sys_b = flight_loop();
  State b = flight_initial();
  IntegratorOptions ob;
  ob.dt = 1e-3;  // RK4 error ~ C h^4: measured ~1e-12 at 20 s (halving h: 16x smaller)
  const char* which = "test-local RKMK4";
  if (registered("rkmk4")) {
    which = "registry rkmk4";
    run_scheme("rkmk4", sys_b, b, 0.0, tf, ob, NullObserver{});
  } else {
    LocalRkmk4 st;
    integrate_const(st, sys_b, b, 0.0, tf, ob.dt);
  }
  const double err = state_error(a, b);
  std::printf("[reference] arkode-v8-expc (rtol 1e-13: %zu steps, %zu rhs, %zu switches) vs %s "
              "(h = 1e-3): %.2e\n",
              sa.steps, sa.rhs_evals, sa.chart_switches, which, err);
  EXPECT_LT(err, 1e-10);
  // The flight is lively: it moved and turned (an idle flight would agree trivially).
  EXPECT_GT((q(a) - q(flight_initial())).norm(), 1.0);
  EXPECT_GT(so3::angle(a.R.transpose() * flight_initial().R), 0.1);
}

// ----------------------------------------------------------------------------------------------
// Bad input, failures, stopping.

template <class F>
std::string invalid_argument_message(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (...) {
    return "<other exception>";
  }
  return "<no exception>";
}

TEST(SundialsBadInput, OptionErrorsNameTheOption) {
  for (const auto& scheme : kSchemes) {
    SCOPED_TRACE(scheme);
    auto run = [&](IntegratorOptions o) {
      RigidBody body;
      LieState<3> x = body_initial();
      run_scheme(scheme, body, x, 0.0, 1.0, o, NullObserver{});
    };
    auto with = [](auto set) {
      IntegratorOptions o;
      set(o);
      return o;
    };
    for (double r : {0.0, -1e-6, std::numeric_limits<double>::quiet_NaN()})
      EXPECT_NE(invalid_argument_message([&] { run(with([&](auto& o) { o.rtol = r; })); }).find("sim.rtol"),
                std::string::npos) << r;
    for (double a : {-1e-12, 0.0, std::numeric_limits<double>::quiet_NaN()})
      EXPECT_NE(invalid_argument_message([&] { run(with([&](auto& o) { o.atol = a; })); }).find("sim.atol"),
                std::string::npos) << a;
    for (double p : {0.0, -0.5, so3::kPi, 3.5, std::numeric_limits<double>::quiet_NaN()})
      EXPECT_NE(invalid_argument_message([&] { run(with([&](auto& o) { o.psi_max = p; })); }).find("sim.psi_max"),
                std::string::npos) << p;
    EXPECT_NE(invalid_argument_message([&] { run(with([](auto& o) { o.dt_max = 0.0; })); }).find("sim.dt_max"),
              std::string::npos);
    EXPECT_NE(invalid_argument_message([&] { run(with([](auto& o) { o.dt_min = 1.0; })); }).find("sim.dt_min"),
              std::string::npos);
    // psi_max just inside (0, pi) is valid (charts up to 3.1 rad, dexp^-1 is regular below 2 pi).
    EXPECT_EQ(invalid_argument_message([&] { run(with([](auto& o) { o.psi_max = 3.1; })); }),
              "<no exception>");
  }
}

/// An accelerating oscillator: x1' = w x2, x2' = -w x1 with w = 3 t^2 (phase t^3), and a slow
/// constant spin. The step the tolerance needs shrinks like 1/w during the run, so a fixed dt_min
/// becomes too large in the middle of it. (A pure quadrature, x' = f(t), would not do for
/// arkode-v8-expc: the Fehlberg 7(8) error estimate h 41/840 (k1 + k11 - k12 - k13) vanishes
/// identically when f does not depend on y, since c1 = c12 = 0 and c11 = c13 = 1.)
struct AcceleratingOscillator {
  using state_type = LieState<2>;
  using deriv_type = LieTangent<2>;
  void operator()(const state_type& s, double t, deriv_type& d) const {
    const double w = 3.0 * t * t;
    d.xi = Vec3(0.0, 0.0, 0.1);
    d.x[0] = w * s.x[1];
    d.x[1] = -w * s.x[0];
  }
};

TEST(SundialsBadInput, DtMinTooLargeFailsWithFlagNameAndTime) {
  for (const auto& scheme : kSchemes) {
    SCOPED_TRACE(scheme);
    AcceleratingOscillator sys;
    LieState<2> x;
    x.x[1] = 1.0;
    IntegratorOptions o;
    o.rtol = 1e-6;
    o.atol = 1e-6;
    o.dt_min = 2e-3;  // measured failure times: BDF 5.7 s, Adams 6.3 s, DP5 7.3 s, V8 13.8 s
    const bool cvode = scheme.rfind("cvode", 0) == 0;
    const auto t0 = std::chrono::steady_clock::now();
    double t_last = 0.0;
    bool thrown = false;
    try {
      run_scheme(scheme, sys, x, 0.0, 15.0, o, [&](double t, const LieState<2>&) {
        t_last = t;
        return true;
      });
    } catch (const IntegratorFailure& e) {
      thrown = true;
      const std::string msg = e.what();
      std::printf("[dt_min] %s\n", msg.c_str());
      // Step-size failures: the error test (or, for CVODE, the corrector) failed at h = hmin.
      const bool named = cvode ? (msg.find("CV_ERR_FAILURE") != std::string::npos ||
                                  msg.find("CV_CONV_FAILURE") != std::string::npos)
                               : msg.find("ARK_ERR_FAILURE") != std::string::npos;
      EXPECT_TRUE(named) << msg;
      EXPECT_NE(msg.find(scheme), std::string::npos) << msg;
      EXPECT_NE(msg.find("sim.dt_min"), std::string::npos) << msg;
      // The time printed in the message is e.t, the last time reached: mid-run, after the
      // observer's last state.
      const auto pos = msg.find("at t = ");
      ASSERT_NE(pos, std::string::npos) << msg;
      EXPECT_EQ(std::stod(msg.substr(pos + 7)), e.t);
      EXPECT_GT(e.t, 2.0);
      EXPECT_LT(e.t, 15.0);
      EXPECT_EQ(e.t, t_last);
    }
    EXPECT_TRUE(thrown);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  }
}

TEST(SundialsBadInput, StepBudgetEndsARunWithTooMuchWork) {
  for (const auto& scheme : kSchemes) {
    SCOPED_TRACE(scheme);
    RigidBody body;
    LieState<3> x = body_initial();
    IntegratorOptions o;
    sd::Extras ex;
    ex.max_steps = 20;
    try {
      sd::integrate(sd::method_from_name(scheme), body, x, 0.0, kBodyT, o, NullObserver{}, ex);
      ADD_FAILURE() << "no failure";
    } catch (const IntegratorFailure& e) {
      EXPECT_NE(std::string(e.what()).find("_TOO_MUCH_WORK"), std::string::npos) << e.what();
      EXPECT_GT(e.t, 0.0);
      EXPECT_LT(e.t, kBodyT);
    }
  }
}

/// An exception thrown by the system inside SUNDIALS' callback comes out unchanged.
struct ThrowingBody : RigidBody {
  double t_throw = 0.5;
  void operator()(const state_type& s, double t, deriv_type& d) const {
    if (t > t_throw) throw std::domain_error("field undefined here");
    RigidBody::operator()(s, t, d);
  }
};

TEST(SundialsFailures, SystemExceptionsPassThroughUnchanged) {
  for (const auto& scheme : kSchemes) {
    SCOPED_TRACE(scheme);
    ThrowingBody body;
    LieState<3> x = body_initial();
    double t_last = 0.0;
    EXPECT_THROW(run_scheme(scheme, body, x, 0.0, 2.0, IntegratorOptions{},
                            [&](double t, const LieState<3>&) {
                              t_last = t;
                              return true;
                            }),
                 std::domain_error);
    EXPECT_LE(t_last, body.t_throw);  // x holds the last accepted state, before the throw
  }
}

TEST(SundialsFailures, ObserverReturningFalseStops) {
  for (const auto& scheme : kSchemes) {
    SCOPED_TRACE(scheme);
    RigidBody body;
    LieState<3> x = body_initial();
    int calls = 0;
    double t_stop = -1.0;
    LieState<3> seen;
    const IntegratorStats st = run_scheme(scheme, body, x, 0.0, kBodyT, IntegratorOptions{},
                                          [&](double t, const LieState<3>& s) {
                                            if (++calls < 6) return true;
                                            t_stop = t;
                                            seen = s;
                                            return false;
                                          });
    EXPECT_EQ(calls, 6);
    EXPECT_TRUE(st.stopped);
    EXPECT_EQ(st.t_end, t_stop);
    EXPECT_EQ(x.R, seen.R);
    EXPECT_EQ(x.x, seen.x);
  }
}

TEST(SundialsRegistry, NamesAreRegistered) {
  for (const auto& scheme : kSchemes) EXPECT_TRUE(registered(scheme)) << scheme;
  EXPECT_TRUE(sd::is_scheme("arkode-v8-expc"));
  EXPECT_FALSE(sd::is_scheme("arkode-v8"));
  EXPECT_THROW(sd::method_from_name("cvode"), std::invalid_argument);
}

}  // namespace
