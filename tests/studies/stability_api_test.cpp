// The stability study through its C++ API (studies/stability/stability.hpp): the step bisection
// against the known stability limits of Lie-Euler and RKMK4 on a linear decay and against
// predicates with a known threshold, the drag crossing of analytic abscissae, the typed rows'
// exact round trips, the hover analysis against hover_jacobian's spectrum, the mode channels, the
// basin's initial attitude in closed form, the grids' counts, the option checks, and the
// library's defaults against the command's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "run_varp.hpp"
#include "varp/control/double_varp.hpp"
#include "varp/integrators/registry.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/laws.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/stability/stability.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;
using namespace varp::studies;

/// The base the command uses without --scenario: a flight 4 m sideways.
Config horizontal() {
  Config c;
  apply_scenario(c, "horizontal");
  return c;
}

/// x' = -lambda x on SO(3) x R (the attitude at rest): a registry scheme integrates it as its
/// Euclidean Runge-Kutta method, whose step is stable iff its amplification |R(-lambda h)| < 1.
struct Decay {
  using state_type = LieState<1>;
  using deriv_type = LieTangent<1>;
  double lambda = 1.0;
  void operator()(const state_type& s, double, deriv_type& d) const {
    d.xi.setZero();
    d.x = -lambda * s.x;
  }
};

/// Pass iff `scheme` at step dt shrinks the decay over 20 steps: |R(-lambda dt)|^20 < 1.
StepTrial decay_trial(const std::string& scheme, double lambda, double dt) {
  Decay sys{lambda};
  Decay::state_type x;
  x.x[0] = 1.0;
  IntegratorOptions o;
  o.dt = dt;
  run_scheme(scheme, sys, x, 0.0, 20.0 * dt, o, [](double, const Decay::state_type&) { return true; });
  StepTrial t;
  t.deviation = std::fabs(x.x[0]);
  t.pass = t.deviation < 1.0;
  if (!t.pass) t.why = "grows";
  return t;
}

// ---------------------------------------------------------------------------------------------
// bracket_max_dt
// ---------------------------------------------------------------------------------------------

TEST(bracket_max_dt, LieEulerOnALinearDecayIsBracketedAtTwoOverLambda) {
  const double lambda = 7.0, limit = 2.0 / lambda;  // |1 - lambda h| < 1
  StepSearch s;
  s.dt0 = 0.01;
  s.cap = 1.0;
  s.rel = 1e-3;
  int calls = 0;
  const StepBracket b = bracket_max_dt(s, [&](double dt) {
    ++calls;
    return decay_trial("lie-euler", lambda, dt);
  });
  ASSERT_TRUE(b.stable && b.unstable);
  EXPECT_LT(*b.stable, limit);
  EXPECT_GE(*b.unstable, limit);
  EXPECT_LE(*b.unstable - *b.stable, s.rel * *b.stable);
  EXPECT_TRUE(b.at_stable.pass);
  EXPECT_FALSE(b.at_unstable.pass);
  EXPECT_EQ(b.at_unstable.why, "grows");
  EXPECT_EQ(b.trials, calls);
}

TEST(bracket_max_dt, Rkmk4OnALinearDecayIsBracketedAtRk4sRealStabilityBoundary) {
  // |1 + z + z^2/2 + z^3/6 + z^4/24| = 1 at z = -2.785293563405282 (the real root of
  // z^3 + 4 z^2 + 12 z + 24 = 0): the classical RK4's interval on the negative real axis.
  const double z = -2.785293563405282;
  ASSERT_NEAR(z * z * z + 4 * z * z + 12 * z + 24, 0.0, 1e-12);
  const double lambda = 3.0, limit = -z / lambda;
  StepSearch s;
  s.dt0 = 0.05;
  s.cap = 5.0;
  s.rel = 1e-4;
  const StepBracket b = bracket_max_dt(s, [&](double dt) { return decay_trial("rkmk4", lambda, dt); });
  ASSERT_TRUE(b.stable && b.unstable);
  EXPECT_LT(*b.stable, limit);
  EXPECT_GE(*b.unstable, limit);
  EXPECT_LE(*b.unstable - *b.stable, s.rel * *b.stable);
}

TEST(bracket_max_dt, AFailingFirstStepIsHalvedUntilItPassesThenBisected) {
  const double threshold = 0.003;
  StepSearch s;
  s.dt0 = 0.1;
  s.cap = 1.0;
  s.rel = 0.01;
  const StepBracket b = bracket_max_dt(s, [&](double dt) { return StepTrial{dt <= threshold, 0.0, ""}; });
  ASSERT_TRUE(b.stable && b.unstable);
  EXPECT_LE(*b.stable, threshold);
  EXPECT_GT(*b.unstable, threshold);
  EXPECT_LE(*b.unstable - *b.stable, s.rel * *b.stable);
  EXPECT_LE(*b.unstable, s.dt0);
}

TEST(bracket_max_dt, WithoutAFailureTheCapIsTheStableEndAndNothingIsUnstable) {
  StepSearch s;
  s.dt0 = 0.1;
  s.cap = 0.5;
  const StepBracket b = bracket_max_dt(s, [](double) { return StepTrial{true, 0.0, ""}; });
  ASSERT_TRUE(b.stable);
  EXPECT_FALSE(b.unstable);
  EXPECT_EQ(*b.stable, 0.5);
  EXPECT_EQ(b.trials, 4);  // 0.1, 0.2, 0.4, then the cap
}

TEST(bracket_max_dt, WithoutAPassItStopsAfterMaxHalvings) {
  StepSearch s;
  s.dt0 = 0.1;
  s.cap = 1.0;
  s.max_halvings = 6;
  const StepBracket b = bracket_max_dt(s, [](double) { return StepTrial{false, 0.0, "no"}; });
  EXPECT_FALSE(b.stable);
  ASSERT_TRUE(b.unstable);
  EXPECT_EQ(*b.unstable, 0.1 / 64.0);
  EXPECT_EQ(b.trials, 7);
}

// ---------------------------------------------------------------------------------------------
// locate_crossing
// ---------------------------------------------------------------------------------------------

std::vector<double> sweep(double lo, double hi, int n) { return SweepRange{lo, hi, n, false}.values(); }

TEST(locate_crossing, BisectsALinearAbscissaToItsRootWithinTheTolerance) {
  const double root = 0.0123456;
  const DragCrossing c = locate_crossing(sweep(0.0, 0.2, 11), [&](double g) { return 0.5 * (root - g); });
  ASSERT_TRUE(c.found);
  EXPECT_LE(c.lo, root);
  EXPECT_GE(c.hi, root);
  EXPECT_LE(c.hi - c.lo, kCrossingTol);
  EXPECT_NEAR(c.crossing(), root, kCrossingTol);
  EXPECT_GT(c.abscissa_lo, 0.0);  // unstable below: stabilising
  EXPECT_LT(c.abscissa_hi, 0.0);
  EXPECT_EQ(c.sweep_lo, 0.0);
  EXPECT_EQ(c.sweep_hi, 0.02);
  EXPECT_EQ(c.sign_changes, 1);
}

TEST(locate_crossing, LocatesTheFirstOfSeveralSignChangesAndCountsThemAll) {
  // Roots at 0.055 and 0.155 (between sweep points): stable between them.
  const DragCrossing c =
      locate_crossing(sweep(0.0, 0.2, 21), [](double g) { return (g - 0.055) * (g - 0.155); });
  ASSERT_TRUE(c.found);
  EXPECT_NEAR(c.crossing(), 0.055, kCrossingTol);
  EXPECT_EQ(c.sign_changes, 2);
}

TEST(locate_crossing, ClaimsNoCrossingThroughTheMarginalBand) {
  // Unstable, then within kMarginalTol of 0, then stable: no neighbouring points off the band
  // with opposite signs.
  const std::vector<double> gs{0.0, 0.1, 0.2};
  const std::vector<double> as{1e-3, 1e-7, -1e-3};
  const DragCrossing c =
      locate_crossing(gs, [&](double g) { return as[static_cast<std::size_t>(std::lround(g * 10))]; });
  EXPECT_FALSE(c.found);
  EXPECT_EQ(c.marginal, 1);
  EXPECT_EQ(c.sign_changes, 0);
  EXPECT_EQ(c.min_abscissa, -1e-3);
  EXPECT_EQ(c.max_abscissa, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Typed rows
// ---------------------------------------------------------------------------------------------

template <class Row>
void expect_round_trip(const Row& r) {
  const std::string text = r.to_text();
  EXPECT_EQ(text.find('\n'), std::string::npos);
  EXPECT_EQ(text.find('\t'), std::string::npos);
  const Row back = Row::from_text(text);
  EXPECT_TRUE(back == r) << text;
  EXPECT_EQ(back.to_text(), text);
}

std::size_t field_count(const std::string& row) { return testing_support::fields(row).size(); }

TEST(stability_rows, DragRowsRoundTripExactly) {
  DragRow r{"double-varp/body", false, 0.1 + 0.2, Vec3::Constant(0.1 + 0.2), -1.0 / 3.0, -1.0 / 3.0, 5e-324,
            HoverMode::yaw};
  expect_round_trip(r);
  r.configured = true;
  r.gamma = 0.0;
  r.drag = Vec3(0.1, 0.1, 0.15);
  r.lead_mode = HoverMode::vertical;
  expect_round_trip(r);
  EXPECT_EQ(field_count(r.to_text()), field_count(drag_sweep_header()));
  EXPECT_THROW(DragRow::from_text("double-varp/body,isotropic,0"), std::runtime_error);
}

TEST(stability_rows, FloorRowsRoundTripExactlyAndTheirCsvHasTheHeadersColumns) {
  FloorRow r;
  r.plane = "C1-mu";
  r.x = 0.1 + 0.2;
  r.y = 5e-324;
  r.abscissa = Vec3(-1.0 / 13.0, std::nextafter(-1.0 / 13.0, 0.0), -0.15 / 1.3);
  r.fast_x = -1.0 / 3.0;
  r.estimate = 13.0 * std::log(80.0);
  r.flight.status = FlightStatus::diverged;
  r.flight.final_distance = 1.0 / 7.0;
  r.flight.met_target = true;
  expect_round_trip(r);
  r.estimate.reset();  // an unstable point has no linear estimate
  r.flight.time_to_target = 52.62;
  expect_round_trip(r);
  EXPECT_EQ(field_count(r.csv()), field_count(floor_grid_header()));
  EXPECT_THROW(FloorRow::from_text("C1-mu,1,2"), std::runtime_error);
}

TEST(stability_rows, DragCrossingsRoundTripExactly) {
  DragCrossing c;
  c.found = true;
  c.lo = 0.004082946777343750;
  c.hi = std::nextafter(c.lo, 1.0);
  c.abscissa_lo = 1.7976931348623157e308;
  c.abscissa_hi = -2.2250738585072014e-308;
  c.sweep_lo = 0.0;
  c.sweep_hi = 0.02;
  c.sign_changes = 3;
  expect_round_trip(c);
  DragCrossing none;
  none.min_abscissa = -0.15;
  none.max_abscissa = 0.0031779;
  none.marginal = 4;
  expect_round_trip(none);
}

TEST(stability_rows, MaxDtRowsRoundTripExactlyWithMissingEnds) {
  MaxDtRow r;
  r.scheme = "lie-euler";
  r.stable = 0.12875;
  r.unstable = 0.13;
  r.criterion = "status ok and settled; q_ref: rkmk4 at dt = 0.000625 s";
  r.deviation_stable = 0.0315554257830683;
  r.failure_unstable = "not settled (final distance 0.075 m)";
  r.trials = 9;
  r.predicted = 0.12499999999999999;
  r.predicted_rho = 0.9998749843730469;
  r.predicted_note = "12.3 % from dt_stable: the flight fails below the linear limit";
  expect_round_trip(r);
  EXPECT_EQ(field_count(r.to_text()), field_count(max_dt_header()));
  r.predicted.reset();
  r.predicted_rho.reset();
  r.predicted_note = "spectral radius < 1 up to the cap 2 s: no linear limit in that range";
  expect_round_trip(r);
  r.unstable.reset();
  r.failure_unstable.clear();
  r.note = "no failure up to the cap 2 s";
  expect_round_trip(r);
  MaxDtRow a;
  a.scheme = "rkmk45";
  a.adaptive = true;
  a.criterion = "adaptive step: no step-size limit";
  expect_round_trip(a);
  EXPECT_EQ(field_count(a.to_text()), field_count(max_dt_header()));
}

TEST(stability_rows, GridRowsRoundTripAndTheirCsvHasTheHeadersColumns) {
  Summary s;
  s.status = FlightStatus::ok;
  s.time_to_target = 52.620000000000005;
  s.final_distance = 0.004172454351859312;
  s.peak_effort = 0.04107719266135109;
  s.realizable = false;
  s.max_tilt_deg = 1.408991523525208;
  s.t_end = 90;
  const GridFlight f = GridFlight::of(s);
  EXPECT_TRUE(f.met_target);
  EXPECT_FALSE(f.met_target_within_limits);  // not realizable
  expect_round_trip(f);
  const GainRow g{"double-varp", Tau2Frame::body, 0.1 + 0.2, 1e-3, f};
  expect_round_trip(g);
  EXPECT_EQ(field_count(g.csv()), 4 + field_count(grid_flight_header()));
  s.status = FlightStatus::integrator_failure;
  s.time_to_target.reset();
  const BasinRow b{"geometric-se3", Tau2Frame::world, -30.0, 26.666666666666668, 0.25, GridFlight::of(s)};
  expect_round_trip(b);
  EXPECT_EQ(field_count(b.csv()), 6 + field_count(grid_flight_header()));
  EXPECT_EQ(testing_support::fields(b.csv())[5], "0");  // the success column
}

// ---------------------------------------------------------------------------------------------
// hover
// ---------------------------------------------------------------------------------------------

TEST(hover_analysis, IsHoverJacobiansSpectrumWithEigenvectorsAndModesPerVariant) {
  StabilityOptions o;
  o.variants = controller_variants();
  const Config base = horizontal();
  const HoverResult r = hover_analysis(o, base);
  ASSERT_EQ(r.variants.size(), controller_variants().size());
  EXPECT_EQ(q(r.equilibrium), base.target.q);
  for (const auto& h : r.variants) {
    const Config c = with_variant(base, h.variant);
    const Eigen::MatrixXd A = hover_jacobian(c, o.fd_step);
    EXPECT_TRUE((h.jacobian.array() == A.array()).all()) << h.variant.name;
    EXPECT_EQ(h.spectrum.abscissa, spectrum(A).abscissa) << h.variant.name;
    EXPECT_EQ(h.layout.dim(), A.rows());
    ASSERT_EQ(h.modes.size(), static_cast<std::size_t>(A.rows()));
    ASSERT_EQ(h.spectrum.eigenvectors.size(), h.spectrum.eigenvalues.size());
    for (std::size_t k = 0; k < h.spectrum.eigenvalues.size(); ++k) {  // A v = lambda v
      const Eigen::VectorXcd& v = h.spectrum.eigenvectors[k];
      const Eigen::VectorXcd res = A.cast<std::complex<double>>() * v - h.spectrum.eigenvalues[k] * v;
      EXPECT_LT(res.norm(), 1e-8 * (1.0 + A.norm()) * v.norm()) << h.variant.name << " " << k;
    }
    EXPECT_LT(h.residual, 1e-9) << h.variant.name;
  }
}

TEST(hover_analysis, ThePapersLawWithoutDragIsUnstableAndWithTheDefaultDragStable) {
  // The checked gain set (C1 = 2, C2 = 0.005): spectral abscissa +0.0032 at Gamma = 0, the default
  // drag diag(0.1, 0.1, 0.15) stabilises it.
  Config base = horizontal();
  base.gains.C1 = 2.0;
  base.gains.C2 = 0.005;
  StabilityOptions o;
  o.variants = {controller_variants().front()};
  EXPECT_EQ(hover_analysis(o, base).variants.front().sign(), -1);
  base.vehicle.drag = Vec3::Zero();
  const HoverVariant h = hover_analysis(o, base).variants.front();
  EXPECT_EQ(h.sign(), 1);
  EXPECT_NEAR(h.spectrum.abscissa, 0.0032, 0.00005);
  EXPECT_EQ(h.modes.front(), HoverMode::horizontal);
}

TEST(mode_of, EachCoordinateAndRotorCombinationFallsInItsChannel) {
  const HoverLayout l{0, 4};  // the rotors plant with motor lag: 16 coordinates
  const auto unit = [&](int i) {
    Eigen::VectorXcd v = Eigen::VectorXcd::Zero(l.dim());
    v[i] = 1.0;
    return v;
  };
  for (const int i : {0, 1, 3, 4, 6, 7, 9, 10}) EXPECT_EQ(mode_of(unit(i), l), HoverMode::horizontal) << i;
  for (const int i : {2, 5}) EXPECT_EQ(mode_of(unit(i), l), HoverMode::yaw) << i;
  for (const int i : {8, 11}) EXPECT_EQ(mode_of(unit(i), l), HoverMode::vertical) << i;
  const auto motors = [&](double a, double b, double c, double d) {
    Eigen::VectorXcd v = Eigen::VectorXcd::Zero(l.dim());
    v.tail<4>() << a, b, c, d;
    return v;
  };
  EXPECT_EQ(mode_of(motors(1, 1, 1, 1), l), HoverMode::vertical);     // collective
  EXPECT_EQ(mode_of(motors(-1, 1, -1, 1), l), HoverMode::yaw);        // the spin pairs
  EXPECT_EQ(mode_of(motors(1, 0, -1, 0), l), HoverMode::horizontal);  // pitch
  EXPECT_THROW(mode_of(Eigen::VectorXcd::Zero(12), l), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// drag, gains, basin
// ---------------------------------------------------------------------------------------------

TEST(drag_analysis, TheCrossingLiesBetweenSweepNeighboursOfOppositeStability) {
  Config base = horizontal();
  base.gains.C1 = 2.0;
  base.gains.C2 = 0.005;
  StabilityOptions o;
  o.drag = SweepRange{0.0, 0.2, 11, false};
  engine::Context ctx(1);
  const DragResult r = drag_analysis(o, base, ctx);
  const std::size_t per = static_cast<std::size_t>(o.drag.n) + 1;
  ASSERT_EQ(r.sweep.size(), o.variants.size() * per);
  ASSERT_EQ(r.crossings.size(), o.variants.size());
  const std::vector<double> gs = o.drag.values();
  for (std::size_t v = 0; v < o.variants.size(); ++v) {
    const DragRow& configured = r.sweep[v * per + per - 1];
    EXPECT_TRUE(configured.configured);
    EXPECT_EQ(configured.drag, base.vehicle.drag);
    const DragCrossing& c = r.crossings[v];
    ASSERT_TRUE(c.found) << o.variants[v].name;
    EXPECT_TRUE(c.sweep_lo <= c.lo && c.hi <= c.sweep_hi);
    std::size_t k = 0;
    while (k < gs.size() && gs[k] != c.sweep_lo) ++k;
    ASSERT_LT(k + 1, gs.size());
    EXPECT_EQ(gs[k + 1], c.sweep_hi);
    const DragRow& below = r.sweep[v * per + k];
    const DragRow& above = r.sweep[v * per + k + 1];
    EXPECT_EQ(below.gamma, c.sweep_lo);
    EXPECT_EQ(stability_sign(below.abscissa) * stability_sign(above.abscissa), -1);
  }
}

TEST(basin_config, TheInitialBodyZAxisIsTheTiltAboutWorldXThenTheYaw) {
  const double yaw = 40.0, tilt = 25.0, omega = 0.7, d = so3::kPi / 180.0;
  const Config c = basin_config(horizontal(), controller_variants()[1], yaw, tilt, omega);
  EXPECT_FALSE(c.init.random);
  EXPECT_EQ(c.controller.tau2_frame, Tau2Frame::body);
  const Mat3 R = so3::Exp(c.init.rotvec);
  const Vec3 ez = R.col(2);
  const Vec3 tilted(0.0, -std::sin(tilt * d), std::cos(tilt * d));  // Exp(tilt e_x) e_z
  const Vec3 expected = so3::Exp(yaw * d * Vec3::UnitZ()) * tilted;
  EXPECT_LT((ez - expected).norm(), 1e-12);
  EXPECT_NEAR(inclination(R) * 180.0 / so3::kPi, tilt, 1e-9);
  EXPECT_EQ(c.init.omega, Vec3(omega, 0.0, 0.0));
}

TEST(grid_analyses, CountsAreTheRowsMeetingTheirSuccessRulesAndDoNotDependOnJobs) {
  StabilityOptions o;
  o.variants = {controller_variants().front()};
  o.x = GridAxis{"gains.C1", {1.0, 8.0, 3, false}};
  o.y = GridAxis{"gains.C2", {0.005, 0.05, 2, false}};
  o.tilt = SweepRange{0.0, 80.0, 3, false};
  o.omega = SweepRange{0.0, 2.0, 2, false};
  const Config base = horizontal();
  engine::Context one(1), two(2);
  const GainMapResult g = gain_map_analysis(o, base, one);
  ASSERT_EQ(g.rows.size(), 6u);
  std::size_t settled = 0;
  for (const auto& r : g.rows)
    settled += r.flight.status == FlightStatus::ok && r.flight.time_to_target.has_value();
  EXPECT_EQ(g.settled, settled);
  EXPECT_EQ(g.rows[1].x, 1.0);  // x outer, y inner
  EXPECT_EQ(g.rows[1].y, 0.05);
  const BasinResult b1 = basin_analysis(o, base, one), b2 = basin_analysis(o, base, two);
  ASSERT_EQ(b1.rows.size(), 6u);
  EXPECT_TRUE(b1.rows == b2.rows);
  std::size_t ok = 0;
  for (const auto& r : b1.rows) ok += r.flight.met_target && r.flight.realizable;
  EXPECT_EQ(b1.successes, ok);
  EXPECT_GT(b1.successes, 0u);  // the level start at rest settles
  EXPECT_LT(b1.successes, b1.rows.size());  // 80 deg at 2 rad/s does not
}

// ---------------------------------------------------------------------------------------------
// Options, run_stability
// ---------------------------------------------------------------------------------------------

std::string refusal(const StabilityOptions& o, const Config& base) {
  try {
    validate_stability(o, base);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(validate_stability, RefusesBadOptionsNamingTheOption) {
  const Config base = horizontal();
  EXPECT_EQ(refusal(StabilityOptions{}, base), "");
  StabilityOptions o;
  o.y.param = "gains.C1";
  EXPECT_EQ(refusal(o, base), "--y: the same parameter as --x (gains.C1)");
  o = {};
  o.x.param = "controller.law";
  EXPECT_EQ(refusal(o, base), "--x: 'controller.law' is not a numeric parameter");
  o = {};
  o.fd_step = 0.5;
  EXPECT_EQ(refusal(o, base).rfind("--fd-step: ", 0), 0u);
  o = {};
  o.variants.clear();
  EXPECT_EQ(refusal(o, base).rfind("--variants: ", 0), 0u);
  o = {};
  o.tilt = SweepRange{10.0, 0.0, 3, false};
  EXPECT_EQ(refusal(o, base).rfind("--tilt: reversed range", 0), 0u);
  o = {};
  o.analyses = {StabilityAnalysis::gains};
  o.x.range = SweepRange{-1.0, 1.0, 3, false};
  EXPECT_EQ(refusal(o, base).rfind("--x: gains.C1 = -1: ", 0), 0u);
  o.analyses = {StabilityAnalysis::hover};  // the grid is checked only where it is flown
  EXPECT_EQ(refusal(o, base), "");
}

// The control-period analysis flies noiseless flights in still air, as its prediction (the
// linearisation at hover) has neither: sensor noise or wind in the base is refused by name.
TEST(validate_stability, TheControlPeriodAnalysisRefusesSensorNoiseAndWindNamingTheOption) {
  StabilityOptions o;
  o.analyses = {StabilityAnalysis::rate};
  Config base = horizontal();
  base.controller.rate = 50.0;  // sensor noise needs a sampled base to be valid at all
  EXPECT_EQ(refusal(o, base), "");
  Config c = base;
  c.sensor.position_sigma = 0.01;
  EXPECT_EQ(refusal(o, c).rfind("--sensor.position_sigma: 0.01: the control-period analysis (--analyses rate) "
                                "flies noiseless flights in still air",
                                0),
            0u)
      << refusal(o, c);
  c = base;
  c.sensor.rate_sigma = 0.1;
  EXPECT_EQ(refusal(o, c).rfind("--sensor.rate_sigma: 0.1: ", 0), 0u) << refusal(o, c);
  c = base;
  c.wind.mean = Vec3(1.0, 0.0, 0.0);
  EXPECT_EQ(refusal(o, c).rfind("--wind.mean: 1,0,0: ", 0), 0u) << refusal(o, c);
  c = base;
  c.wind.turbulence = Turbulence::light;
  EXPECT_EQ(refusal(o, c).rfind("--wind.turbulence: light: ", 0), 0u) << refusal(o, c);
  o.analyses = {StabilityAnalysis::hover};  // only where the rate analysis runs
  EXPECT_EQ(refusal(o, c), "");
}

// The step analysis doubles sim.dt past 1 / rate and predicts from the continuous loop: a sampled
// base is refused by name; the control-period analysis takes one (it sets the rate itself).
TEST(validate_stability, TheStepAnalysisRefusesASampledBaseNamingControllerRate) {
  StabilityOptions o;
  o.analyses = {StabilityAnalysis::dt};
  Config base = horizontal();
  EXPECT_EQ(refusal(o, base), "");
  base.controller.rate = 50.0;
  EXPECT_EQ(refusal(o, base).rfind("--controller.rate: the step analysis (--analyses dt) varies sim.dt of the "
                                   "continuous law",
                                   0),
            0u)
      << refusal(o, base);
  EXPECT_NE(refusal(o, base).find("got 50 Hz"), std::string::npos) << refusal(o, base);
  o.analyses = {StabilityAnalysis::rate};
  EXPECT_EQ(refusal(o, base), "");
}

TEST(controller_variants, EachIsARegisteredLawUnderItsOwnNameWithThePapersLawFirstByDefault) {
  std::vector<std::string> names;
  for (const auto& v : controller_variants()) {
    EXPECT_NE(find_law(v.law), nullptr) << v.name << ": " << v.law << " is not in the law registry";
    EXPECT_EQ(v.name.rfind(v.law, 0), 0u) << v.name;  // "law" or "law/frame"
    EXPECT_EQ(std::count(names.begin(), names.end(), v.name), 0) << v.name;
    names.push_back(v.name);
  }
  ASSERT_FALSE(default_variants().empty());
  EXPECT_EQ(default_variants().front().law, law_names().front());  // the paper's law
}

TEST(parse_variants, AllListsEveryVariantOnceAfterThoseNamedFirst) {
  EXPECT_EQ(parse_variants("--variants", ""), default_variants());
  EXPECT_EQ(parse_variants("--variants", "all"), controller_variants());
  const auto v = parse_variants("--variants", "geometric-se3,all");
  ASSERT_EQ(v.size(), controller_variants().size());
  EXPECT_EQ(v.front().name, "geometric-se3");
  EXPECT_EQ(v[1].name, "double-varp/world");
  EXPECT_THROW(parse_variants("--variants", "double-varp"), ConfigError);
}

TEST(SweepRange, EndsAreExactAndLogSpacingIsGeometric) {
  const std::vector<double> v = parse_sweep_range("--drag-sweep", "0:0.2:11", false, false).values();
  ASSERT_EQ(v.size(), 11u);
  EXPECT_EQ(v[3], 0.06);  // rounded to 12 digits, not 0.06000000000000001
  EXPECT_EQ(v.back(), 0.2);
  const std::vector<double> g = parse_sweep_range("--x", "log:1:8:4", false, true).values();
  EXPECT_EQ(g.front(), 1.0);
  EXPECT_EQ(g.back(), 8.0);
  EXPECT_NEAR(g[1], 2.0, 1e-12);
  EXPECT_NEAR(g[2], 4.0, 1e-12);
}

TEST(run_stability, RunsOnlyTheSelectedAnalysesAndListsTheirFiles) {
  StabilityOptions o;
  o.analyses = {StabilityAnalysis::drag, StabilityAnalysis::hover};
  o.drag = SweepRange{0.0, 0.2, 3, false};
  engine::Context ctx(1);
  const StabilityResult r = run_stability(o, horizontal(), ctx);
  EXPECT_TRUE(r.hover && r.drag);
  EXPECT_FALSE(r.dt || r.gains || r.basin);
  EXPECT_EQ(stability_files(r),
            (std::vector<std::string>{"hover.json", "drag_sweep.csv", "drag_crossing.json", "config.ini",
                                      "manifest.json"}));
  EXPECT_EQ(stability_summary(r).size(), 2 * o.variants.size());
}

TEST(run_stability, ARefusedReferenceFlightLeavesNoPartialRun) {
  const fs::path out = fs::temp_directory_path() / ("varp_stability_api-" + std::to_string(::getpid()));
  fs::remove_all(out.string() + ".partial");
  Config base = horizontal();
  base.sim.tf = 0.5;  // does not settle
  StabilityOptions o;
  o.dt_cap = 0.1;
  engine::Context ctx(1);
  ctx.resume_in(out);
  try {
    (void)run_stability(o, base, ctx);
    ADD_FAILURE() << "run_stability accepted a reference flight that does not settle";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("does not settle"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

TEST(run_stability, AResumedRunReadsEveryRowBackFromThePartialLogsUnchanged) {
  // A first run that is not finished leaves its rows in <out>.partial; a second run of the same
  // options evaluates nothing and decodes the logged rows into the same results.
  const fs::path out = fs::temp_directory_path() / ("varp_stability_resume-" + std::to_string(::getpid()));
  fs::remove_all(out.string() + ".partial");
  StabilityOptions o;
  o.analyses = {StabilityAnalysis::drag, StabilityAnalysis::dt, StabilityAnalysis::gains,
                StabilityAnalysis::basin};
  o.drag = SweepRange{0.0, 0.2, 3, false};
  o.schemes = {"lie-euler", "rkmk45"};
  o.dt_rel = 0.1;
  o.x = GridAxis{"gains.C1", {1.0, 8.0, 2, false}};
  o.y = GridAxis{"gains.C2", {0.005, 0.05, 2, false}};
  o.tilt = SweepRange{0.0, 60.0, 2, false};
  o.omega = SweepRange{0.0, 1.0, 2, false};
  const Config base = horizontal();
  engine::Context first(2);
  first.resume_in(out);
  const StabilityResult a = run_stability(o, base, first);
  const std::size_t items = a.drag->sweep.size() + a.drag->crossings.size() + a.dt->rows.size() +
                            a.gains->rows.size() + a.basin->rows.size();
  EXPECT_EQ(first.evaluated(), items);
  engine::Context again(1);
  again.resume_in(out);
  const StabilityResult b = run_stability(o, base, again);
  EXPECT_EQ(again.evaluated(), 0u);
  EXPECT_EQ(again.resumed(), items);
  EXPECT_TRUE(b.drag->sweep == a.drag->sweep);
  EXPECT_TRUE(b.drag->crossings == a.drag->crossings);
  EXPECT_TRUE(b.dt->rows == a.dt->rows);
  EXPECT_TRUE(b.gains->rows == a.gains->rows);
  EXPECT_TRUE(b.basin->rows == a.basin->rows);
  EXPECT_EQ(b.basin->successes, a.basin->successes);
  again.finish();
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
}

/// The library's defaults are the command's: a run through the API with StabilityOptions{} writes
/// the files `varp stability` writes with its defaults.
class stability_api_command : public testing_support::VarpCommandTest {};

TEST_F(stability_api_command, DefaultOptionsWriteTheFilesOfTheCommandsDefaults) {
  const auto res = run("stability --out cli --analyses hover,drag --drag-sweep 0:0.2:5");
  ASSERT_EQ(res.code, 0) << res.err;
  StabilityOptions o;
  o.analyses = {StabilityAnalysis::hover, StabilityAnalysis::drag};
  o.drag = SweepRange{0.0, 0.2, 5, false};
  engine::Context ctx(1);
  const StabilityResult r = run_stability(o, horizontal(), ctx);
  write_stability(r, engine::RunRecord{"stability", {"varp", "stability"}, {}}, path("api"));
  for (const char* f : {"hover.json", "drag_sweep.csv", "drag_crossing.json", "config.ini"})
    EXPECT_EQ(file(std::string("api/") + f), file(std::string("cli/") + f)) << f;
  std::string lines;
  for (const auto& l : stability_summary(r)) lines += l + "\n";
  EXPECT_EQ(lines + "wrote cli\n", res.out);
}

}  // namespace
}  // namespace varp
