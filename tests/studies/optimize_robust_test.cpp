// Robust gains (`varp optimize --robust K`, varp/studies/optimize/mismatch.hpp) through the C++ API:
// the seeded mismatch draws, where a mismatch acts (the true vehicle, not the controller's model),
// the quantile aggregate on constructed rows, that a nominal member flies today's flights bit for
// bit, and a small robust run: its nominal search is the plain search, its validation agrees with
// the plain validation, and its numbers do not depend on the threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/system.hpp"
#include "varp/studies/optimize/optimize.hpp"

namespace varp {
namespace {

using namespace studies;

// ---------------------------------------------------------------- the draws

TEST(optimize_robust, MismatchDrawsFillTheirRangesAndRepeatForTheirSeedOnly) {
  MismatchRanges r;
  r.mass = 0.1;
  r.inertia = 0.2;
  r.tau_lo = 0.02;
  r.tau_hi = 0.08;
  const auto& dims = mismatch_dimensions();
  ASSERT_EQ(dims.size(), 5u);
  const std::vector<Mismatch> a = draw_mismatches(r, 7, 400, kMismatchOffset);
  ASSERT_EQ(a.size(), 400u);
  // mass +-10 %, each inertia +-20 %, the time constant in [0.02, 0.08] s.
  const double ranges[5][2] = {{-0.1, 0.1}, {-0.2, 0.2}, {-0.2, 0.2}, {-0.2, 0.2}, {0.02, 0.08}};
  for (std::size_t i = 0; i < dims.size(); ++i) {
    const double lo = ranges[i][0], hi = ranges[i][1];
    double mn = hi, mx = lo;
    for (const auto& m : a) {
      ASSERT_EQ(m.values.size(), dims.size());
      EXPECT_GE(m.values[i], lo) << dims[i].name;
      EXPECT_LT(m.values[i], hi) << dims[i].name;
      mn = std::min(mn, m.values[i]);
      mx = std::max(mx, m.values[i]);
    }
    // 400 uniform draws leave less than 3 % of the range uncovered at either end.
    EXPECT_LT(mn, lo + 0.03 * (hi - lo)) << dims[i].name;
    EXPECT_GT(mx, hi - 0.03 * (hi - lo)) << dims[i].name;
  }
  // Seeded: the same seed gives the same set, another seed or offset another one.
  const std::vector<Mismatch> again = draw_mismatches(r, 7, 3, kMismatchOffset);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(again[k].values, a[k].values);
    EXPECT_EQ(again[k].seed, derive_seed(7, kMismatchOffset + k));
  }
  EXPECT_NE(draw_mismatches(r, 8, 1, kMismatchOffset)[0].values, a[0].values);
  EXPECT_NE(draw_mismatches(r, 7, 1, kHeldOutMismatchOffset)[0].values, a[0].values);
  // The axes are drawn independently.
  EXPECT_NE(a[0].values[1], a[0].values[2]);
}

TEST(optimize_robust, AMismatchChangesTheTrueVehicleAndPinsWhatTheControllerBelieves) {
  Config c;
  const VehicleParams nominal = c.vehicle;
  const Mismatch m{0, 0, {0.1, -0.2, 0.05, 0.2, 0.07}};
  apply_mismatch(m, c);
  EXPECT_DOUBLE_EQ(c.vehicle.mass, nominal.mass * 1.1);
  EXPECT_DOUBLE_EQ(c.vehicle.Jx, nominal.Jx * 0.8);
  EXPECT_DOUBLE_EQ(c.vehicle.Jy, nominal.Jy * 1.05);
  EXPECT_DOUBLE_EQ(c.vehicle.Jz, nominal.Jz * 1.2);
  EXPECT_EQ(c.vehicle.motor_tau, 0.07);
  const VehicleParams believed = model_vehicle(c.vehicle, c.model);
  EXPECT_EQ(believed.mass, nominal.mass);
  EXPECT_EQ(believed.Jx, nominal.Jx);
  EXPECT_EQ(believed.Jz, nominal.Jz);
  // A controller that already believes another mass: the vehicle is drawn around that belief.
  Config d;
  d.model.mass = 0.7;
  apply_mismatch(m, d);
  EXPECT_DOUBLE_EQ(d.vehicle.mass, 0.77);
  EXPECT_EQ(*d.model.mass, 0.7);
}

// A true vehicle 10 % heavier than the controller's model, double-varp on the ideal plant: the
// throttle law eta = exp(C_eta eps_z) with thrust eta M_model g / R33 holds the weight M g at
// eta = M / M_model = 1.1, so the drone settles ln(1.1) / C_eta = 0.953 m BELOW the target (the
// plant test's mismatch, a controller's mass 10 % high, settles it as far above). The sign tells
// that the draw reached the plant and not the model.
/// Keeps the last recorded row of a flight.
struct LastRow final : TrajectorySink {
  void row(const FlightSample& s) override { last = s; }
  FlightSample last;
};

TEST(optimize_robust, ATenPercentHeavierVehicleSagsBelowTheTargetByTheThrottleLawsOffset) {
  Config c = scenario_config("above");
  c.sim.tf = 150.0;
  apply_mismatch(Mismatch{0, 0, {0.1, 0.0, 0.0, 0.0, c.vehicle.motor_tau}}, c);
  LastRow rows;
  const Summary s = run_flight(c, &rows);
  ASSERT_EQ(s.status, FlightStatus::ok) << s.reason;
  EXPECT_FALSE(s.met_target());
  const Vec3 off = q(rows.last.x) - c.target.q;
  EXPECT_NEAR(off.z(), -std::log(1.1) / c.gains.Ceta, 5e-3);
  EXPECT_LT(std::hypot(off.x(), off.y()), 0.05);
}

// ---------------------------------------------------------------- the aggregate

FlightResult row(double time, double band = -1.0, bool met = true) {
  FlightResult f;
  f.time = time;
  f.band = band;
  f.met = met;
  f.min_w2 = 1.0;
  f.min_r33 = 1.0;
  return f;
}

TEST(optimize_robust, TheQuantileIsTheCeilQKthSmallestBlockAndTheConstraintsTheWorstFlight) {
  ObjectiveSpec o;
  o.w_t = 1.0;
  o.w_e = 0.0;  // J_i = T_i
  // Four blocks of two flights; block means 3, 1, 4, 2. The best block holds the worst band margin.
  const std::vector<FlightResult> flights{row(2), row(4), row(1, 7.5, false), row(1), row(5), row(3), row(2), row(2)};
  EXPECT_EQ(block_objectives(flights, 4, o, 100.0), (std::vector<double>{3, 1, 4, 2}));
  const struct { double q, j; } cases[] = {{1.0, 4}, {0.75, 3}, {0.5, 2}, {0.26, 2}, {0.25, 1}, {0.01, 1}};
  for (const auto& k : cases) {
    const Evaluation e = aggregate_robust({}, flights, 4, o, k.q, 100.0);
    EXPECT_EQ(e.objective, k.j) << "q = " << k.q;
    EXPECT_EQ(e.time_agg, k.j) << "q = " << k.q;
    EXPECT_EQ(e.time_term + e.effort_term, e.objective);
    EXPECT_EQ(e.c[0], 7.5);   // c_band over every flight of every mismatch
    EXPECT_EQ(e.settled, 7u);
    EXPECT_EQ(e.flights.size(), 8u);
  }
  EXPECT_EQ(quantile_index({5, 5, 1}, 1.0), 0u);  // ties: the first
  EXPECT_EQ(quantile_index({5, std::nan(""), 1}, 1.0), 1u);  // an undefined objective is the worst
  EXPECT_EQ(quantile_index({5, std::nan(""), 1}, 0.5), 0u);
  EXPECT_THROW(aggregate_robust({}, flights, 3, o, 1.0, 100.0), std::invalid_argument);
  EXPECT_THROW(quantile_index({}, 1.0), std::invalid_argument);
}

// ---------------------------------------------------------------- the nominal member

ScenarioSetOptions one_scenario(std::size_t validate) {
  ScenarioSetOptions o;
  o.scenarios = {"above"};
  o.validate = validate;
  o.overrides = [](Config& c) { c.sim.tf = 20.0; };
  return o;
}

TEST(optimize_robust, ANominalMemberFliesTodaysFlightsBitForBit) {
  Config base;
  const std::vector<Variable> vars = make_variables(parse_variable_requests("gains.C1=1:9", base, {}), base, {});
  const ScenarioSet set = make_scenario_set(one_scenario(0), 1, vars);
  engine::Context ctx(1);
  const Mismatch nominal{0, 0, {0.0, 0.0, 0.0, 0.0, base.vehicle.motor_tau}};
  const std::vector<Flight> robust = under_mismatches(set.flights, {nominal, nominal}, "m");
  ASSERT_EQ(robust.size(), 2u);
  EXPECT_EQ(robust[1].name, "above@m0");
  const std::vector<double> x{3.0};
  const ObjectiveSpec o;
  const Evaluation today = aggregate(x, fly(ctx, set.flights, vars, x, o), o, base.vehicle.w_min);
  const Evaluation e = aggregate_robust(x, fly(ctx, robust, vars, x, o), 2, o, 1.0, base.vehicle.w_min);
  EXPECT_EQ(e.objective, today.objective);
  EXPECT_EQ(e.c, today.c);
  EXPECT_EQ(e.flights[0], today.flights[0]);
  EXPECT_EQ(e.flights[1], today.flights[0]);
}

// ---------------------------------------------------------------- a robust run

OptimizeOptions small_robust_options() {
  OptimizeOptions o;
  o.params = parse_variable_requests("gains.C1=1:9", Config{}, {});
  o.set = one_scenario(2);
  o.search.algorithm = "LN_COBYLA";
  o.search.budget = 4;
  o.sensitivity.mode = SensitivityMode::off;
  o.seed = 3;
  o.robust.mismatches = 3;
  return o;
}

TEST(optimize_robust, ARobustRunKeepsThePlainSearchAndAgreesWithThePlainValidation) {
  const OptimizeOptions o = small_robust_options();
  OptimizeOptions plain = o;
  plain.robust = RobustOptions{};
  const Config base;
  engine::Context one(1), two(2);
  const OptimizeResult r = run_optimize(o, base, two);
  const OptimizeResult p = run_optimize(plain, base, one);
  // The nominal search is the plain one, evaluation for evaluation.
  ASSERT_EQ(r.nominal_history.size(), p.history.size());
  for (std::size_t i = 0; i < p.history.size(); ++i) {
    EXPECT_EQ(r.nominal_history[i].e.x, p.history[i].e.x);
    EXPECT_EQ(r.nominal_history[i].e.objective, p.history[i].e.objective);
    EXPECT_EQ(r.nominal_history[i].e.c, p.history[i].e.c);
  }
  // Every evaluation of the robust search flies the set under each of the 3 mismatches.
  EXPECT_EQ(r.set.searched().size(), 3u);
  for (const auto& h : r.history) EXPECT_EQ(h.e.flights.size(), 3u);
  EXPECT_EQ(r.history[0].e.objective, aggregate_robust(r.history[0].e.x, r.history[0].e.flights, 3,
                                                       o.objective, 1.0, base.vehicle.w_min).objective);
  // The validation: the robust optimum without a mismatch is the plain validation of that point.
  ASSERT_TRUE(r.robust.computed());
  EXPECT_EQ(r.robust.robust.nominal, r.validation.best_summary.objective);
  EXPECT_EQ(r.robust.start.nominal, r.validation.start_summary.objective);
  EXPECT_EQ(r.robust.nominal.x, p.best_evaluation().x);
  EXPECT_EQ(r.robust.nominal.nominal, p.validation.best_summary.objective);
  for (const RobustPoint* pt : {&r.robust.start, &r.robust.nominal, &r.robust.robust}) {
    ASSERT_EQ(pt->per_mismatch.size(), 3u);
    EXPECT_EQ(pt->worst, *std::max_element(pt->per_mismatch.begin(), pt->per_mismatch.end()));
    EXPECT_EQ(pt->quantile, pt->worst);  // q = 1
    EXPECT_EQ(pt->n, 6u);                // 2 held-out flights x 3 held-out mismatches
    // The mismatches reach the flights: each flies differently.
    EXPECT_NE(pt->per_mismatch[0], pt->per_mismatch[1]);
    EXPECT_NE(pt->per_mismatch[0], pt->nominal);
  }
  EXPECT_NE(r.history[0].e.flights[0], r.history[0].e.flights[1]);
  // The same numbers on one thread.
  const OptimizeResult r1 = run_optimize(o, base, one);
  ASSERT_EQ(r1.history.size(), r.history.size());
  for (std::size_t i = 0; i < r.history.size(); ++i) EXPECT_EQ(r1.history[i].e.objective, r.history[i].e.objective);
  EXPECT_EQ(r1.robust.robust.per_mismatch, r.robust.robust.per_mismatch);
}

TEST(optimize_robust, RefusesOptionsOutOfRangeNamingTheOption) {
  const auto message = [](auto change) {
    OptimizeOptions o = small_robust_options();
    change(o);
    try {
      check_optimize_options(o);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message([](OptimizeOptions&) {}), "accepted");
  EXPECT_EQ(message([](OptimizeOptions& o) { o.robust.quantile = 0.0; }).rfind("--robust-quantile:", 0), 0u);
  EXPECT_EQ(message([](OptimizeOptions& o) { o.robust.quantile = 1.5; }).rfind("--robust-quantile:", 0), 0u);
  EXPECT_EQ(message([](OptimizeOptions& o) { o.robust.ranges.mass = -0.1; }).rfind("--mass-mismatch:", 0), 0u);
  EXPECT_EQ(message([](OptimizeOptions& o) { o.robust.ranges.inertia = 1.0; }).rfind("--inertia-mismatch:", 0), 0u);
  EXPECT_EQ(message([](OptimizeOptions& o) { o.robust.ranges.tau_lo = 0.2; }).rfind("--motor-tau-range:", 0), 0u);
  EXPECT_EQ(message([](OptimizeOptions& o) { o.robust.mismatches = kMaxMismatches + 1; }).rfind("--robust:", 0), 0u);
  EXPECT_EQ(message([](OptimizeOptions& o) { o.pareto.levels = 2; }).rfind("--pareto:", 0), 0u);
  EXPECT_EQ(message([](OptimizeOptions& o) { o.sensitivity.mode = SensitivityMode::on; }).rfind("--sensitivities:", 0), 0u);
  EXPECT_EQ(message([](OptimizeOptions& o) { o.set.validate = 0; }).rfind("--validate:", 0), 0u);
  // Without --robust the ranges are not looked at by the robust checks' cross-conditions.
  EXPECT_EQ(message([](OptimizeOptions& o) {
              o.robust.mismatches = 0;
              o.pareto.levels = 2;
            }),
            "accepted");
}

}  // namespace
}  // namespace varp
