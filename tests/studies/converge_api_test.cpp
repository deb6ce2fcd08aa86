// The convergence study through its C++ API (studies/converge/converge.hpp): the run rows round
// trip exactly, the order fit and the cost interpolation obey their closed forms, a scheme's
// orders come from its typed rows, and the flight problem is the configured closed loop (law and
// plant), not always the paper's double-VARP loop.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/converge/converge.hpp"

namespace varp::studies {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

void expect_same_run(const ConvergeRun& a, const ConvergeRun& b) {
  EXPECT_EQ(a.scheme, b.scheme);
  EXPECT_EQ(a.adaptive, b.adaptive);
  EXPECT_TRUE(same(a.h, b.h)) << a.h << " " << b.h;
  EXPECT_TRUE(same(a.error, b.error)) << a.error << " " << b.error;
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.rhs_evals, b.rhs_evals);
  EXPECT_EQ(a.rejected, b.rejected);
  EXPECT_EQ(a.projections, b.projections);
  EXPECT_EQ(a.chart_switches, b.chart_switches);
  EXPECT_TRUE(same(a.orth_defect, b.orth_defect));
  EXPECT_TRUE(same(a.energy_drift, b.energy_drift));
  EXPECT_EQ(a.failed, b.failed);
  EXPECT_TRUE(same(a.wall_s, b.wall_s));
}

TEST(ConvergeRun, RoundTripsEveryFieldToTheLastBit) {
  ConvergeRun ok;
  ok.scheme = "rkmk45";
  ok.adaptive = true;
  ok.h = 1e-7;
  ok.error = 0.1 + 0.2;  // not a short decimal
  ok.steps = 123;
  ok.rhs_evals = 861;
  ok.rejected = 4;
  ok.projections = 2;
  ok.chart_switches = 1;
  ok.orth_defect = 3.0e-15 / 7.0;
  ok.energy_drift = -1.0 / 3.0;
  ok.wall_s = 0.0123456789;
  ConvergeRun failed;
  failed.scheme = "cvode-bdf-quat";
  failed.h = 0.04;
  failed.failed = true;  // error and energy drift nan
  for (const ConvergeRun& r : {ok, failed}) {
    const ConvergeRun back = ConvergeRun::from_text(r.to_text());
    expect_same_run(back, r);
    EXPECT_EQ(back.to_text(), r.to_text());
  }
  EXPECT_EQ(failed.csv_row(), "cvode-bdf-quat,dt,0.04,nan,0,0,0,0,0,0,nan,failed");
  EXPECT_EQ(ok.to_text().substr(0, ok.csv_row().size()), ok.csv_row());
}

TEST(ConvergeRun, RefusesARowThatIsNotOne) {
  EXPECT_THROW(ConvergeRun::from_text("rkmk4,dt,0.01"), std::runtime_error);
  EXPECT_THROW(ConvergeRun::from_text("rkmk4,step,0.01,1e-3,1,4,0,0,0,0,nan,ok,0.1"), std::runtime_error);
  EXPECT_THROW(ConvergeRun::from_text("rkmk4,dt,0.01,1e-3,1,4,0,0,0,0,nan,maybe,0.1"), std::runtime_error);
  EXPECT_THROW(ConvergeRun::from_text("rkmk4,dt,0.01,x,1,4,0,0,0,0,nan,ok,0.1"), std::runtime_error);
}

/// (h, C h^p) at h = h0, h0/2, ...
std::vector<std::pair<double, double>> power_law(double C, double p, double h0, int n) {
  std::vector<std::pair<double, double>> v;
  for (int i = 0; i < n; ++i) {
    const double h = h0 / std::pow(2.0, i);
    v.emplace_back(h, C * std::pow(h, p));
  }
  return v;
}

TEST(EstimateOrder, IsTheExponentAndConstantOfAnExactPowerLaw) {
  const OrderEstimate e = estimate_order(power_law(3.0, 4.0, 0.04, 6), 0.0);
  ASSERT_TRUE(e.fit);
  EXPECT_NEAR(e.fit->slope, 4.0, 1e-12);
  EXPECT_NEAR(std::exp(e.fit->intercept), 3.0, 1e-9);
  EXPECT_LT(e.fit->residual, 1e-12);
  EXPECT_EQ(e.fit->n, 6u);
  EXPECT_EQ(e.h_max, 0.04);
  EXPECT_EQ(e.h_min, 0.04 / 32.0);
}

TEST(EstimateOrder, LeavesOutErrorsAtTheFloorAndACoarsePreAsymptoticPoint) {
  auto pts = power_law(1.0, 2.0, 0.04, 6);  // errors 1.6e-3 ... 1.5625e-6
  pts.front().second *= 50.0;               // the coarsest step is far from the asymptotic range
  pts.back().second = 1e-20;                // and the finest reached the reference's accuracy
  pts.emplace_back(0.3, kNaN);              // a failed run
  const OrderEstimate e = estimate_order(pts, 1e-12);
  ASSERT_TRUE(e.fit);
  EXPECT_NEAR(e.fit->slope, 2.0, 1e-12);
  EXPECT_EQ(e.fit->n, 4u);
  EXPECT_EQ(e.h_max, 0.02);
  EXPECT_EQ(e.h_min, 0.04 / 16.0);
}

TEST(EstimateOrder, GivesNoOrderWithFewerThanTwoErrorsAboveTheFloor) {
  const OrderEstimate e = estimate_order({{0.02, 1e-3}, {0.01, 1e-14}, {0.005, 0.0}}, 1e-13);
  EXPECT_FALSE(e.fit);
  EXPECT_NE(e.note.find("fewer than two errors above the floor 1e-13"), std::string::npos) << e.note;
}

TEST(CostAt, IsTheLogLogInterpolationBetweenTheBracketingRuns) {
  // cost = 10 error^(-1/2) through (1e-2, 100) and (1e-6, 10^4): at 1e-4 it is 10^3.
  const std::vector<std::pair<double, double>> curve{{1e-6, 1e4}, {1e-2, 100.0}, {1.0, 10.0}};
  ASSERT_TRUE(cost_at(curve, 1e-4));
  EXPECT_NEAR(*cost_at(curve, 1e-4), 1e3, 1e-9);
  EXPECT_NEAR(*cost_at(curve, 1e-2), 100.0, 1e-10);  // a bracket's end: its own cost
  EXPECT_FALSE(cost_at(curve, 1e-8));  // no run reached it
  EXPECT_FALSE(cost_at(curve, 2.0));
  EXPECT_FALSE(cost_at({{1e-6, 0.0}, {1e-2, 100.0}}, 1e-4));  // a cost of 0 has no logarithm
  EXPECT_EQ(*cost_at({{1e-9, 42.0}}, 1e-8), 42.0);           // one run, below the target
  EXPECT_FALSE(cost_at({{1e-7, 42.0}}, 1e-8));
}

ConvergeRun run_of(const std::string& scheme, bool adaptive, double h, double error, double rhs) {
  ConvergeRun r;
  r.scheme = scheme;
  r.adaptive = adaptive;
  r.h = h;
  r.error = error;
  r.rhs_evals = static_cast<std::size_t>(std::llround(rhs));
  r.failed = std::isnan(error);
  r.wall_s = 1e-6 * rhs;
  return r;
}

TEST(SchemeOrders, AreFittedFromEachSchemesOwnRowsAndFlagAFalseClaim) {
  std::vector<ConvergeRun> runs;
  for (const auto& [h, e] : power_law(2.0, 4.0, 0.04, 5)) runs.push_back(run_of("rkmk4", false, h, e, 4 / h));
  runs.push_back(run_of("rkmk4", false, 0.08, std::numeric_limits<double>::infinity(), 50));  // blew up: no point
  for (const auto& [h, e] : power_law(1.0, 2.0, 0.04, 5))
    runs.push_back(run_of("rkmk4-bad-weights", false, h, e, 4 / h));
  for (const auto& [h, e] : power_law(5.0, 1.0, 1e-4, 4)) runs.push_back(run_of("rkmk45", true, h, e, 1e-2 / h));
  runs.push_back(run_of("rkmk45", true, 1.0, kNaN, 7));  // failed: in no cost curve
  const auto orders = scheme_orders(runs, {"rkmk4", "rkmk4-bad-weights", "rkmk45"}, 1e-13);
  ASSERT_EQ(orders.size(), 3u);
  EXPECT_EQ(orders[0].scheme, "rkmk4");
  EXPECT_NEAR(orders[0].estimate.fit->slope, 4.0, 1e-12);
  EXPECT_EQ(orders[0].nominal_order, 4);
  EXPECT_EQ(orders[0].deficient(), std::optional<bool>(false));
  EXPECT_NEAR(orders[1].estimate.fit->slope, 2.0, 1e-12);
  EXPECT_EQ(orders[1].deficient(), std::optional<bool>(true));  // claims 4, is 2
  EXPECT_NEAR(orders[2].estimate.fit->slope, 1.0, 1e-12);
  EXPECT_EQ(orders[2].deficient(), std::nullopt);  // adaptive: no nominal slope against tol
  // rkmk4: error 2 h^4, rhs 4/h, so rhs = 4 (error/2)^(-1/4) at every target the runs bracket.
  ASSERT_EQ(orders[0].costs.size(), converge_cost_targets().size());
  for (const auto& c : orders[0].costs) {
    const double e_min = 2.0 * std::pow(0.04 / 16.0, 4.0), e_max = 2.0 * std::pow(0.04, 4.0);
    if (c.target < e_min || c.target > e_max) {
      EXPECT_FALSE(c.rhs_evals) << c.target;
      continue;
    }
    ASSERT_TRUE(c.rhs_evals) << c.target;
    EXPECT_NEAR(*c.rhs_evals, 4.0 * std::pow(c.target / 2.0, -0.25), 1e-9 * *c.rhs_evals) << c.target;
  }
  EXPECT_TRUE(orders[2].costs[0].rhs_evals);  // 1e-4 lies within the successful runs' errors
}

ConvergeOptions quick(const std::string& problem, std::vector<std::string> schemes) {
  ConvergeOptions o;
  o.problem = problem;
  o.schemes = std::move(schemes);
  o.dts = {0.02, 0.01, 0.005, 0.0025};
  o.tols = {1e-6, 1e-8};
  o.repeats = 1;
  return o;
}

TEST(RunConverge, OrdersOnTheClosedFormBodyAreTheNominalOnes) {
  Config cfg;
  cfg.init.omega = Vec3(1.0, 0.5, 2.0);
  cfg.init.rotvec = Vec3(0.3, -0.2, 0.1);
  cfg.sim.tf = 2.0;
  engine::Context ctx(2);
  const ConvergeResult r = run_converge(quick("rigid-body", {"lie-euler", "rkmk2", "rkmk4"}), cfg, ctx);
  EXPECT_EQ(r.state_dim, 3);
  EXPECT_EQ(r.runs.size(), 12u);
  EXPECT_LT(r.reference.difference, 1e-10);  // arkode-v8-expc against the closed form
  ASSERT_EQ(r.orders.size(), 3u);
  for (const auto& o : r.orders) {
    ASSERT_TRUE(o.estimate.fit) << o.scheme;
    EXPECT_NEAR(o.estimate.fit->slope, o.nominal_order, 0.2) << o.scheme;
  }
}

/// The horizontal flight (Fig. 6) over its first 3 s with `law` on `plant`.
Config flight_config(const std::string& law, const std::string& plant = "ideal", double motor_tau = 0.0) {
  Config c;
  apply_scenario(c, "horizontal");
  c.sim.tf = 3.0;
  c.controller.law = law;
  c.controller.plant = plant;
  c.vehicle.motor_tau = motor_tau;
  validate(c);
  return c;
}

TEST(RunConverge, TheFlightIsTheConfiguredLawOnTheConfiguredPlant) {
  engine::Context ctx(2);
  const auto o = quick("flight", {"lie-euler", "rkmk4"});
  const ConvergeResult varp = run_converge(o, flight_config("double-varp"), ctx);
  const ConvergeResult se3 = run_converge(o, flight_config("geometric-se3"), ctx);
  EXPECT_EQ(varp.state_dim, 9);
  EXPECT_EQ(se3.state_dim, 9);
  ASSERT_EQ(se3.runs.size(), varp.runs.size());
  for (std::size_t i = 0; i < se3.runs.size(); ++i)
    EXPECT_GT(std::abs(se3.runs[i].error - varp.runs[i].error), 0.1 * varp.runs[i].error) << i;
  // Each law's reference is its own flight: the flight driver with the primary reference's
  // integrator ends where the reference does, and the two laws end in different places.
  for (const auto* r : {&varp, &se3}) {
    Config c = r->config;
    c.sim.integrator = "arkode-v8-expc";
    c.sim.rtol = 1e-13;
    c.sim.atol = 1e-14;
    const Summary s = run_flight(c);
    const Vec3 q = r->reference.primary_state.x.segment<3>(3);
    const Vec3 target = flight_environment(c).targets.points.back();
    EXPECT_NEAR(s.final_distance, (target - q).norm(), 1e-8) << c.controller.law;
  }
  EXPECT_GT((varp.reference.primary_state.x - se3.reference.primary_state.x).norm(), 1e-3);
  for (const auto& ord : se3.orders) {
    ASSERT_TRUE(ord.estimate.fit) << ord.scheme;
    EXPECT_NEAR(ord.estimate.fit->slope, ord.nominal_order, 0.2) << ord.scheme;
  }
}

TEST(RunConverge, TheFlightStateCarriesTheReferenceSystemAndTheMotors) {
  engine::Context ctx(2);
  const auto o = quick("flight", {"rkmk4"});
  EXPECT_EQ(run_converge(o, flight_config("so3-varp-full"), ctx).state_dim, 9 + 6);
  const ConvergeResult motors = run_converge(o, flight_config("double-varp", "rotors", 0.02), ctx);
  EXPECT_EQ(motors.state_dim, 9 + 4);
  ASSERT_TRUE(motors.orders[0].estimate.fit);
  EXPECT_NEAR(motors.orders[0].estimate.fit->slope, 4.0, 0.4);
}

TEST(CheckConverge, RefusesWhatMeasuresNothingNamingTheOption) {
  const auto message = [](const ConvergeOptions& o, const Config& c) {
    try {
      check_converge(o, c);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ConvergeOptions o;
  const std::string eq = message(o, Config{});  // the default flight: hover at its target
  EXPECT_NE(eq.find("--problem flight: the initial state is an equilibrium"), std::string::npos) << eq;
  EXPECT_NE(eq.find("--scenario"), std::string::npos) << eq;
  const Config moving = flight_config("double-varp");
  EXPECT_EQ(message(o, moving), "");
  o.schemes = {};
  EXPECT_EQ(message(o, moving), "--schemes: empty list");
  o = ConvergeOptions{};
  o.dts = {0.01, -0.01};
  EXPECT_EQ(message(o, moving), "--dts: expected positive numbers, got -0.01");
  o = ConvergeOptions{};
  o.tols = {};
  EXPECT_EQ(message(o, moving), "--tols: empty list");
  o = ConvergeOptions{};
  o.dts = {4.0};
  EXPECT_EQ(message(o, moving), "--dts: step 4 exceeds the final time 3");
  // The levels of --dts are steps of the continuous loop: a sampled controller would cut the
  // longer ones at its samples.
  o = ConvergeOptions{};
  Config sampled = moving;
  sampled.controller.rate = 100.0;
  const std::string rate = message(o, sampled);
  EXPECT_EQ(rate.rfind("--controller.rate: --problem flight measures the schemes on the continuous closed loop", 0),
            0u)
      << rate;
  EXPECT_NE(rate.find("got 100 Hz"), std::string::npos) << rate;
  o = ConvergeOptions{};
  o.problem = "pendulum";
  EXPECT_EQ(message(o, moving), "--problem: unknown problem 'pendulum' (valid: flight, rigid-body, so3-varp)");
}

}  // namespace
}  // namespace varp::studies
