// Obstacles in the studies (docs/obstacles.md): the Monte Carlo outcome rates and their Wilson
// intervals, the optimiser's clearance constraint, and compare's outcome and clearance columns.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/sim/laws.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/compare/compare.hpp"
#include "varp/studies/montecarlo/montecarlo.hpp"
#include "varp/studies/optimize/optimize.hpp"
#include "varp/studies/optimize/scenario_set.hpp"
#include "varp/studies/optimize/variables.hpp"

namespace varp {
namespace obstacle_studies_test {

using namespace studies;

/// horizontal (start at the origin, target 4 m along x), a short flight, and `settings` on top.
Config obstacle_flight(const std::vector<std::pair<std::string, std::string>>& settings) {
  Config c = scenario_config("horizontal");
  set_param(c, "sim.tf", "12");
  for (const auto& [name, value] : settings) set_param(c, name, value);
  validate(c);
  return c;
}

// ---------------------------------------------------------------- Monte Carlo

TEST(MonteCarloOutcomes, TheWilsonIntervalOfThreeInTenIsTheClosedForm) {
  // (k + z^2/2 -+ z sqrt(k (n - k) / n + z^2 / 4)) / (n + z^2), z = 1.959964: (0.1078, 0.6032).
  const OutcomeRate r = OutcomeRate::of(3, 10);
  EXPECT_EQ(r.count, 3u);
  EXPECT_DOUBLE_EQ(r.rate, 0.3);
  EXPECT_NEAR(r.interval.first, 0.10779126740630103, 1e-15);
  EXPECT_NEAR(r.interval.second, 0.6032218525388546, 1e-15);
  // The ends are exact at 0 and n.
  EXPECT_EQ(OutcomeRate::of(0, 7).interval.first, 0.0);
  EXPECT_EQ(OutcomeRate::of(7, 7).interval.second, 1.0);
}

TEST(MonteCarloOutcomes, RatesAddUpAndMatchThePerSampleStatuses) {
  // geometric-se3 has no avoidance: random spheres across the path make some flights collide.
  Config base = obstacle_flight({{"controller.law", "geometric-se3"},
                                 {"obstacles.random_count", "2"},
                                 {"obstacles.random_spread", "1.0"},
                                 {"obstacles.random_radius_max", "0.4"}});
  MonteCarloOptions o;
  o.samples = 8;
  o.seed = 5;
  engine::Context ctx(1);
  const MonteCarloResult r = run_montecarlo(o, base, ctx);
  ASSERT_EQ(r.samples.size(), 8u);
  std::map<std::string, std::size_t> count;
  for (const auto& s : r.samples) {
    count[to_string(s.status)] += 1;
    count["success"] += s.success;
    ASSERT_TRUE(s.min_clearance.has_value());  // every flight has obstacles
    if (s.status == FlightStatus::collision) {
      EXPECT_LT(*s.min_clearance, 0.0);
    }
    EXPECT_TRUE(s.success <= (s.status == FlightStatus::ok));
    // The samples.csv row gives back the clearance columns.
    const MonteCarloSample back = MonteCarloSample::from_text(s.to_text());
    EXPECT_EQ(back.min_clearance, s.min_clearance);
    EXPECT_EQ(back.min_clearance_obstacle, s.min_clearance_obstacle);
    EXPECT_EQ(back.min_clearance_t, s.min_clearance_t);
  }
  std::size_t outcomes = 0;
  for (const auto& name : montecarlo_outcomes()) {
    const OutcomeRate& rate = r.outcomes.at(name);
    EXPECT_EQ(rate.count, count[name]) << name;
    EXPECT_DOUBLE_EQ(rate.rate, static_cast<double>(count[name]) / 8.0) << name;
    EXPECT_LE(rate.interval.first, rate.rate);
    EXPECT_GE(rate.interval.second, rate.rate);
    outcomes += rate.count;
  }
  EXPECT_LE(outcomes, 8u);  // at most one outcome per flight; the rest failed otherwise
  EXPECT_EQ(r.outcomes.at("success").count, r.successes);
  EXPECT_GT(r.outcomes.at("collision").count, 0u);  // the case is built to collide sometimes
  EXPECT_LT(r.outcomes.at("collision").count, 8u);
}

// A placement that fails for some flights' seeds: one sphere of radius 1.66916 m on the 4 m
// segment of horizontal, spread 0, fits only for u in (0.49979, 0.50021) (clearance > 0 at both
// ends with the body radius 0.33 m): p = 7e-4 a draw, so about half the seeds find no place in
// 1000 draws. The base's own seed is one that does.
TEST(MonteCarloOutcomes, ARandomSphereWithoutPlaceForOneFlightsSeedRefusesTheStudyBeforeAnyFlight) {
  Config base = obstacle_flight({});
  for (const auto& [name, value] : std::vector<std::pair<std::string, std::string>>{
           {"obstacles.random_count", "1"},
           {"obstacles.random_spread", "0"},
           {"obstacles.random_radius_min", "1.66916"},
           {"obstacles.random_radius_max", "1.66916"},
           {"obstacles.random_keep_out", "0"}})  // a place for about half the seeds
    set_param(base, name, value);
  const auto places = [](const Config& c) {
    try {
      (void)flight_obstacles(c);
    } catch (const ConfigError&) {
      return false;
    }
    return true;
  };
  while (!places(base) && base.sim.seed < 200) ++base.sim.seed;
  ASSERT_LT(base.sim.seed, 200u);
  validate(base);
  MonteCarloOptions o;
  o.samples = 30;
  // A study seed whose flight 0 finds a place (so a check at flight time would fly it first) and
  // a later one does not.
  std::size_t bad = 0;
  for (o.seed = 1; o.seed < 100; ++o.seed) {
    bad = 0;
    while (bad < o.samples && places(montecarlo_flight_config(base, o.seed, bad))) ++bad;
    if (bad > 0 && bad < o.samples) break;
  }
  ASSERT_LT(o.seed, 100u);
  const std::uint64_t bad_seed = montecarlo_flight_config(base, o.seed, bad).sim.seed;
  engine::Context ctx(1);
  try {
    (void)run_montecarlo(o, base, ctx);
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("--obstacles.random_count: Monte Carlo flight " + std::to_string(bad) + " of 30: random sphere 1 of 1", 0),
              0u) << m;
    EXPECT_NE(m.find("sim.seed = " + std::to_string(bad_seed)), std::string::npos) << m;
    EXPECT_NE(m.find("lower --obstacles.random_radius_max"), std::string::npos) << m;
    EXPECT_NE(m.find("raise --obstacles.random_spread"), std::string::npos) << m;
  }
  EXPECT_EQ(ctx.evaluated(), 0u);  // refused before the first flight
}

// ---------------------------------------------------------------- optimize: c_clearance

FlightResult flight_with_clearance(std::optional<double> clearance, FlightStatus status = FlightStatus::ok) {
  FlightResult f;
  f.status = status;
  f.time = 5.0;
  f.min_r33 = 1.0;  // level: within the other limits
  f.clearance = clearance;
  return f;
}

TEST(OptimizeClearance, TheConstraintIsTheBoundMinusTheWorstSignedClearance) {
  ObjectiveSpec o;
  o.min_clearance = 0.1;
  EXPECT_EQ(constraint_names(o, false), (std::vector<std::string>{"c_band", "c_w2", "c_r33", "c_stopped", "c_clearance"}));
  // A flight without obstacles does not count; a collision counts with its penetration.
  const Evaluation e = aggregate({}, {flight_with_clearance(0.4), flight_with_clearance(std::nullopt),
                                      flight_with_clearance(-0.05, FlightStatus::collision)},
                                 o, 100.0);
  ASSERT_EQ(e.c.size(), 5u);
  EXPECT_DOUBLE_EQ(e.c[4], 0.1 - (-0.05));
  EXPECT_EQ(e.c[3], 1.0);  // c_stopped counts the collision too
  const Evaluation clear = aggregate({}, {flight_with_clearance(0.4), flight_with_clearance(0.25)}, o, 100.0);
  EXPECT_DOUBLE_EQ(clear.c[4], 0.1 - 0.25);
  // Within the limits only at the bound.
  EXPECT_TRUE(flight_with_clearance(0.1).within_limits(o));
  EXPECT_FALSE(flight_with_clearance(0.09).within_limits(o));
  // A flight without obstacles has no clearance to bound: within the limits, as the constraint
  // leaves it out (validation's "flights within limits" must agree with the search's feasibility).
  EXPECT_TRUE(flight_with_clearance(std::nullopt).within_limits(o));
  // Its row keeps the clearance.
  const FlightResult f = flight_with_clearance(-1.0 / 3.0, FlightStatus::collision);
  EXPECT_EQ(FlightResult::from_text(f.to_text()), f);
  EXPECT_EQ(FlightResult::from_text(flight_with_clearance(std::nullopt).to_text()), flight_with_clearance(std::nullopt));
}

TEST(OptimizeClearance, ABoundIsRefusedWhenNotFiniteAndVoidWithoutObstacles) {
  ObjectiveSpec o;
  o.min_clearance = std::numeric_limits<double>::infinity();
  try {
    check_objective(o);
    FAIL() << "accepted an infinite clearance bound";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "--min-clearance: must be a finite distance (m)");
  }
  // Without obstacles the bound constrains nothing: c_clearance is -inf (satisfied, as NLopt sees
  // it: -kBadConstraint), whatever the bound.
  ObjectiveSpec bound;
  bound.min_clearance = 5.0;
  const Evaluation e = aggregate({}, {flight_with_clearance(std::nullopt)}, bound, 100.0);
  EXPECT_EQ(e.c.back(), -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(e.feasible());
}

TEST(OptimizeClearance, TheSearchKeepsTheRandomFieldsOfItsStartPoint) {
  // The derived keep-out depends on obstacles.Cr (a decision variable here): the scenario set
  // fixes it at the start point, so a flight meets the same spheres at every point of the search.
  ScenarioSetOptions o;
  o.scenarios = {"horizontal"};
  o.random = 2;
  o.validate = 2;
  o.overrides = [](Config& c) {
    set_param(c, "obstacles.random_count", "2");
    set_param(c, "obstacles.Cr", "0.1");
    set_param(c, "obstacles.lr", "0.2");
  };
  Config base;
  o.overrides(base);
  const std::vector<Variable> vars =
      make_variables(parse_variable_requests("obstacles.Cr=0.05:2", base, {}), base, {});
  const ScenarioSet set = make_scenario_set(o, 4, vars);
  for (const auto* flights : {&set.flights, &set.held_out})
    for (const Flight& f : *flights) {
      ASSERT_TRUE(f.cfg.obstacles.random_keep_out.has_value()) << f.name;
      Config free = f.cfg;
      free.obstacles.random_keep_out.reset();
      EXPECT_EQ(*f.cfg.obstacles.random_keep_out, random_keep_out_m(free)) << f.name;
      Config moved = f.cfg;
      vars[0].set(moved, 1.5);  // another point of the search: the same spheres
      Config moved_free = moved;
      moved_free.obstacles.random_keep_out.reset();
      ASSERT_GT(random_keep_out_m(moved_free), random_keep_out_m(free));  // would have moved them
      const std::vector<Sphere> a = flight_obstacles(f.cfg), b = flight_obstacles(moved);
      ASSERT_EQ(a.size(), b.size());
      for (std::size_t j = 0; j < a.size(); ++j) EXPECT_EQ(a[j].c_W, b[j].c_W) << f.name;
    }
}

TEST(OptimizeClearance, FromGainsThatCollideTheOptimumClearsTheSphereAndHeldOutRandomFields) {
  // One random sphere (weak repulsion, Cr = 0.05) near the path of horizontal: the default gains
  // fly into it. The held-out flights draw new fields (other seeds).
  const std::vector<std::pair<std::string, std::string>> field{
      {"sim.tf", "15"},
      {"obstacles.Cr", "0.05"},
      {"obstacles.random_count", "1"},
      {"obstacles.random_spread", "0.4"},
      {"obstacles.random_radius_min", "0.4"},
      {"obstacles.random_radius_max", "0.5"},
      // Nearer the target than the derived keep-out (1.38 m for Cr = 0.05): in a 15 s flight the
      // spheres that far back would be met only on the slow final approach.
      {"obstacles.random_keep_out", "0.8"}};
  OptimizeOptions o;
  o.set.scenarios = {"horizontal"};
  o.set.validate = 6;
  o.set.overrides = [field](Config& c) {
    for (const auto& [name, value] : field) set_param(c, name, value);
  };
  o.search.budget = 40;
  o.seed = 2;
  o.objective.min_clearance = 0.05;
  engine::Context ctx(1);
  const OptimizeResult r = run_optimize(o, obstacle_flight(field), ctx);
  ASSERT_EQ(r.constraint_names.back(), "c_clearance");
  const FlightResult& start = r.start().flights.at(0);
  EXPECT_EQ(start.status, FlightStatus::collision);
  ASSERT_TRUE(start.clearance.has_value());
  EXPECT_LT(*start.clearance, 0.0);
  EXPECT_DOUBLE_EQ(r.start().c.back(), 0.05 - *start.clearance);  // continuous through the collision
  const Evaluation& best = r.best_evaluation();
  ASSERT_TRUE(best.feasible());
  EXPECT_EQ(best.flights.at(0).status, FlightStatus::ok);
  EXPECT_GE(*best.flights.at(0).clearance, 0.05);
  // Held out: fields the search never saw. The start gains collide on some; the optimum on none.
  ASSERT_EQ(r.validation.best_summary.n, 6u);
  EXPECT_GT(r.validation.start_summary.collisions, 0u);
  EXPECT_EQ(r.validation.best_summary.collisions, 0u);
  ASSERT_TRUE(r.validation.best_summary.min_clearance.has_value());
  EXPECT_GT(*r.validation.best_summary.min_clearance, 0.0);
}

}  // namespace obstacle_studies_test
}  // namespace varp
