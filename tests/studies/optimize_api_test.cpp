// `varp optimize` through its C++ API (varp/studies/optimize): the per-flight row's codec, the
// aggregation of flights into an objective and constraints, best_row's choice, the unit-cube
// mapping of the variables, one NLopt phase (budget, cache), the search's budget split, the Pareto
// levels' bounds, and run_optimize against the command's own files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "run_varp.hpp"
#include "varp/sim/laws.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/system.hpp"
#include "varp/studies/optimize/optimize.hpp"

namespace varp {
namespace {

using namespace studies;
constexpr double kInf = std::numeric_limits<double>::infinity();

FlightResult flight_result(double time, double effort) {
  FlightResult f;
  f.time = time;
  f.effort = effort;
  return f;
}

// ---------------------------------------------------------------- the flight row

TEST(optimize_api, FlightRowRoundTripsEveryDigitAndTheMissingSettlingTime) {
  FlightResult r;
  r.status = FlightStatus::undefined_state;
  r.met = false;
  r.time = 0.1 + 0.2;
  r.effort = 1.0 / 3.0;
  r.band = -kInf;  // nothing measured
  r.min_w2 = 1e-300;
  r.min_r33 = -0.7071067811865476;
  r.max_tilt = 123.456789012345;
  EXPECT_EQ(FlightResult::from_text(r.to_text()), r);
  r.status = FlightStatus::ok;
  r.met = true;
  r.time_to_target = 2.0 / 7.0;
  EXPECT_EQ(FlightResult::from_text(r.to_text()), r);
  EXPECT_EQ(r.to_text().find_first_of("\t\n"), std::string::npos);
  EXPECT_THROW(FlightResult::from_text("ok 1 2"), std::runtime_error);
  EXPECT_THROW(FlightResult::from_text("landed 1 1 1 1 1 1 1 -"), std::runtime_error);
}

TEST(optimize_api, NonFiniteConstraintsReachNloptAsALargeViolationOrALargeMargin) {
  EXPECT_EQ(nlopt_value(kInf), kBadConstraint);
  EXPECT_EQ(nlopt_value(std::nan("")), kBadConstraint);
  EXPECT_EQ(nlopt_value(-kInf), -kBadConstraint);
  EXPECT_EQ(nlopt_value(-3.5), -3.5);
  EXPECT_EQ(kBadConstraint, 1e6);
}

// ---------------------------------------------------------------- aggregate

TEST(optimize_api, MeanAggregateIsTheMeanOfTimeAndEffortWeighted) {
  ObjectiveSpec o;  // w_t = 1, w_e = 10
  const Evaluation e = aggregate({1.0}, {flight_result(10.0, 1.0), flight_result(4.0, 3.0)}, o, 100.0);
  EXPECT_DOUBLE_EQ(e.time_agg, 7.0);
  EXPECT_DOUBLE_EQ(e.effort_agg, 2.0);
  EXPECT_DOUBLE_EQ(e.time_term, 7.0);
  EXPECT_DOUBLE_EQ(e.effort_term, 20.0);
  EXPECT_DOUBLE_EQ(e.objective, 27.0);  // the mean of J_1 = 20 and J_2 = 34
  EXPECT_EQ(e.x, std::vector<double>{1.0});
}

TEST(optimize_api, WorstAggregateIsTheFlightWithTheLargestObjectiveNotTheLongestTime) {
  ObjectiveSpec o;
  o.aggregate = Aggregate::worst;
  // J = 10 + 10 = 20 for the longer flight, 4 + 30 = 34 for the costlier one.
  const Evaluation e =
      aggregate({}, {flight_result(10.0, 1.0), flight_result(4.0, 3.0), flight_result(1.0, 0.5)}, o, 100.0);
  EXPECT_EQ(e.time_agg, 4.0);
  EXPECT_EQ(e.effort_agg, 3.0);
  EXPECT_EQ(e.objective, 34.0);
}

TEST(optimize_api, ConstraintsAreTheWorstCaseOverTheFlightsInTheOrderOfTheirNames) {
  ObjectiveSpec o;
  o.max_tilt = 30.0;
  FlightResult a = flight_result(1.0, 2.0), b = flight_result(1.0, 4.0);
  a.band = -5.0, a.min_w2 = 2e4, a.min_r33 = 0.9, a.max_tilt = 12.0, a.met = true;
  b.band = 7.0, b.min_w2 = 5e3, b.min_r33 = 0.6, b.max_tilt = 41.0, b.status = FlightStatus::diverged;
  const Evaluation e = aggregate({}, {a, b}, o, 100.0, 2.5);
  const std::vector<std::string> names = constraint_names(o, true);
  EXPECT_EQ(names, (std::vector<std::string>{"c_band", "c_w2", "c_r33", "c_stopped", "c_tilt", "c_effort"}));
  ASSERT_EQ(e.c.size(), names.size());
  EXPECT_EQ(e.c[0], 7.0);              // the largest band violation
  EXPECT_EQ(e.c[1], -5e3 / 1e4);       // -min w^2 / w_min^2
  EXPECT_EQ(e.c[2], -0.6);             // -min R33
  EXPECT_EQ(e.c[3], 1.0);              // one flight not ok
  EXPECT_EQ(e.c[4], 41.0 - 30.0);      // the largest tilt above the bound
  EXPECT_EQ(e.c[5], 3.0 - 2.5);        // the mean effort above the Pareto bound
  EXPECT_EQ(e.settled, 1u);
  EXPECT_FALSE(e.feasible());
  EXPECT_EQ(e.violation(), 11.0);
  EXPECT_EQ(constraint_names(ObjectiveSpec{}, false).size(), 4u);
  EXPECT_EQ(aggregate({}, {a}, ObjectiveSpec{}, 100.0).c.size(), 4u);
  EXPECT_TRUE(aggregate({}, {a}, ObjectiveSpec{}, 100.0).feasible());
}

// ---------------------------------------------------------------- best_row

HistoryRow history_row(std::size_t index, const std::string& phase, double objective, std::vector<double> c,
               double time = 0.0) {
  HistoryRow h;
  h.index = index;
  h.phase = phase;
  h.e.objective = objective;
  h.e.time_agg = time;
  h.e.c = std::move(c);
  return h;
}

TEST(optimize_api, BestRowIsTheLowestFeasibleObjectiveAndTheEarliestOfEqualOnes) {
  const std::vector<HistoryRow> h{history_row(1, "start", 1.0, {0.5}),
                                  history_row(2, "global", 5.0, {-1.0}),
                                  history_row(3, "global", 3.0, {0.0}),
                                  history_row(4, "local", 3.0, {-2.0}),
                                  history_row(5, "pareto1", 9.0, {-1.0}, 0.5),
                                  history_row(6, "pareto1", 2.0, {-1.0}, 0.7)};
  EXPECT_EQ(best_row(h), 5u);  // the lowest feasible objective, whatever the phase
  EXPECT_EQ(best_row(h, {"start", "global", "local"}), 2u);  // row 3, not the equal row 4 after it
  EXPECT_EQ(best_row(h, {"local"}), 3u);
  EXPECT_EQ(best_row(h, {"pareto1"}, true), 4u);  // time_only: the lower aggregated time
  EXPECT_EQ(best_row(h, {"start"}), 0u);          // the only row, infeasible
  EXPECT_THROW(best_row(h, {"pareto2"}), std::invalid_argument);
}

TEST(optimize_api, BestRowIsTheLeastViolationWhenNothingIsFeasible) {
  const std::vector<HistoryRow> h{history_row(1, "start", 1.0, {3.0, -1.0}),
                                  history_row(2, "search", 0.5, {0.2, std::nan("")}),
                                  history_row(3, "search", 9.0, {0.4, 0.1}),
                                  history_row(4, "search", 2.0, {-1.0, 0.4})};
  // Violations 3, 1e6 (NaN), 0.4, 0.4: the earliest of the two least.
  EXPECT_EQ(best_row(h), 2u);
}

// ---------------------------------------------------------------- the variables

TEST(optimize_api, LogScaleMapsTheMiddleOfTheUnitIntervalToTheGeometricMean) {
  Variable v;
  v.lo = 1.0;
  v.hi = 100.0;
  v.log = true;
  EXPECT_NEAR(v.from_unit(0.5), 10.0, 1e-12);
  EXPECT_DOUBLE_EQ(v.from_unit(-1.0), 1.0);  // clamped to the cube
  EXPECT_DOUBLE_EQ(v.from_unit(2.0), 100.0);
  EXPECT_NEAR(v.to_unit(v.from_unit(0.3)), 0.3, 1e-15);
  v.log = false;
  EXPECT_DOUBLE_EQ(v.from_unit(0.5), 50.5);
  EXPECT_DOUBLE_EQ(v.to_unit(25.75), 0.25);
  v.hi = v.lo;
  EXPECT_EQ(v.to_unit(1.0), 0.0);
}

TEST(optimize_api, DefaultVariablesAreTheLawsGainsFromTheBaseWithinTheirBounds) {
  Config base;
  base.gains.C1 = 2.5;
  const std::vector<Variable> vars = make_variables({}, base, {"gains.mu"});
  ASSERT_EQ(vars.size(), default_params(base.controller.law).size());
  EXPECT_EQ(vars[0].name, "gains.C1");
  EXPECT_EQ(vars[0].start, 2.5);
  EXPECT_EQ(vars[0].lo, 0.2);
  EXPECT_EQ(vars[0].hi, 40.0);
  EXPECT_TRUE(vars[0].log);
  for (const auto& v : vars) EXPECT_EQ(v.log, v.name != "gains.mu") << v.name;
  // Parameters outside the gain table: a decade either side of a positive start.
  base.sim.tf = 8.0;
  const auto tf = make_variables({{"sim.tf", std::nullopt}}, base, {});
  EXPECT_EQ(tf[0].lo, 0.8);
  EXPECT_EQ(tf[0].hi, 80.0);
}

TEST(optimize_api, DefaultBoundsOfTheGainsAreTheIntervalsOfTheReadme) {
  // README "Optimisation": C1 [0.2, 40], l1 [0.05, 20], C2 [0.001, 0.5], l2 [2, 2000],
  // Ceta [0.01, 2], mu [0.05, 10], kv [0.2, 20], kappa [0.05, 20].
  const std::vector<std::pair<std::string, std::pair<double, double>>> documented{
      {"gains.C1", {0.2, 40.0}},   {"gains.l1", {0.05, 20.0}}, {"gains.C2", {0.001, 0.5}},
      {"gains.l2", {2.0, 2000.0}}, {"gains.Ceta", {0.01, 2.0}}, {"gains.mu", {0.05, 10.0}},
      {"gains.kv", {0.2, 20.0}},   {"gains.kappa", {0.05, 20.0}}};
  for (const auto& [name, bounds] : documented)
    EXPECT_EQ(default_bounds(*find_param(name), 1.0), bounds) << name;
  // Any other number: a decade either side of a positive start, nothing for a start <= 0.
  EXPECT_EQ(default_bounds(*find_param("gains.se3_kx"), 0.5), std::make_pair(0.05, 5.0));
  EXPECT_FALSE(default_bounds(*find_param("gains.se3_kx"), 0.0));
}

TEST(optimize_api, BadVariablesAreRefusedNamingTheOption) {
  const auto message = [](auto&& f) {
    try {
      f();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const Config base;
  EXPECT_EQ(message([&] { parse_variable_requests("gains.C1=3", base, {}); }),
            "--params: gains.C1: expected bounds LO:HI after '=', got '3'");
  EXPECT_EQ(message([&] { parse_variable_requests(" , ", base, {}); }), "--params: no parameter given");
  // Item by item: the first item's bad bounds before the second item's unknown name, and a bad
  // --linear name before an empty list.
  EXPECT_EQ(message([&] { parse_variable_requests("gains.C1=5:3,gains.zz", base, {}); }),
            "--params: gains.C1: the lower bound 5 exceeds the upper bound 3");
  EXPECT_EQ(message([&] { parse_variable_requests("", base, {"gains.mu"}); }),
            "--linear: 'gains.mu' is not one of --params");
  EXPECT_EQ(message([&] { make_variables({{"gains.C1", std::make_pair(0.5, 3.0)}}, base, {}); }),
            "--params: gains.C1: the start value 4 (the base configuration's; set it with --gains.C1=...) is "
            "outside the bounds [0.5, 3]");
  EXPECT_EQ(message([&] { make_variables({{"gains.C1", std::nullopt}}, base, {"gains.C2"}); }),
            "--linear: 'gains.C2' is not one of --params");
  const auto r = parse_variable_requests("gains.C1 = 1 : 9, gains.C2", base, {"gains.C2"});
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].bounds, std::make_pair(1.0, 9.0));
  EXPECT_FALSE(r[1].bounds);
}

// ---------------------------------------------------------------- the phases

/// One variable (gains.C1 in [1, 9]) and the horizontal scenario alone: a cheap set.
struct OneGainSet {
  Config base;
  std::vector<Variable> vars = make_variables(parse_variable_requests("gains.C1=1:9", base, {}), base, {});
  ScenarioSet set = make_scenario_set(one_scenario(), 1, vars);
  engine::Context ctx{1};
  SetEvaluator ev{ctx, set.flights, vars, ObjectiveSpec{}, base.vehicle.w_min};

  static ScenarioSetOptions one_scenario() {
    ScenarioSetOptions o;
    o.scenarios = {"horizontal"};
    o.validate = 0;
    return o;
  }
};

std::size_t rows_of(const std::vector<HistoryRow>& h, const std::string& phase) {
  return static_cast<std::size_t>(
      std::count_if(h.begin(), h.end(), [&](const HistoryRow& r) { return r.phase == phase; }));
}

TEST(optimize_api, APhaseFliesEachPointOnceAndStopsAtItsBudget) {
  OneGainSet s;
  std::vector<HistoryRow> history;
  Phase::Cache cache;
  const std::vector<double> u0 = to_unit(s.vars, start_point(s.vars));
  Phase p(s.ev, history, cache, "search", 4, std::nullopt, false, false);
  EXPECT_EQ(p.run("LN_COBYLA", u0, 0.0, 0), "MAXEVAL_REACHED");
  EXPECT_EQ(p.evaluations(), 4u);
  EXPECT_EQ(s.ev.count(), 4u);  // NLopt asks for the objective and the constraints: flown once
  ASSERT_EQ(history.size(), 4u);
  for (std::size_t i = 0; i < history.size(); ++i) {
    EXPECT_EQ(history[i].index, i + 1);
    EXPECT_EQ(history[i].phase, "search");
  }
  // The same run again with a budget of 6, sharing the cache: COBYLA proposes the same 4 points
  // first, which are not flown again; 2 points are new.
  Phase q(s.ev, history, cache, "again", 6, std::nullopt, false, false);
  EXPECT_EQ(q.run("LN_COBYLA", u0, 0.0, 0), "MAXEVAL_REACHED");
  EXPECT_EQ(q.evaluations(), 2u);
  EXPECT_EQ(s.ev.count(), 6u);
  ASSERT_EQ(history.size(), 6u);
  EXPECT_EQ(rows_of(history, "again"), 2u);
}

TEST(optimize_api, TheDefaultPairGivesTheGlobalSearchSixTenthsOfTheBudgetAfterTheStart) {
  OneGainSet s;
  std::vector<HistoryRow> history;
  SearchOptions o;
  o.budget = 9;  // the start, then 8: ceil(0.6 * 8) = 5 global, the rest local
  const std::vector<PhaseResult> results = search(s.ev, history, o, false);
  ASSERT_FALSE(history.empty());
  EXPECT_EQ(history[0].phase, "start");
  EXPECT_EQ(history[0].e.x, start_point(s.vars));
  // ISRES makes its 5 evaluations; at most one of them (the start) is answered by the cache.
  const std::size_t global = rows_of(history, "global");
  EXPECT_GE(global, 4u);
  EXPECT_LE(global, 5u);
  EXPECT_LE(rows_of(history, "local"), 8 - global);
  EXPECT_LE(history.size(), o.budget);
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].phase, "global");
  EXPECT_EQ(results[1].phase, "local");
  o.budget = 1;  // the start only
  history.clear();
  EXPECT_TRUE(search(s.ev, history, o, false).empty());
  EXPECT_EQ(history.size(), 1u);
}

TEST(optimize_api, ParetoLevelsSpreadTheirEffortBoundsEvenlyOverTheRange) {
  ParetoOptions o;  // [0.5, 1.5]
  o.levels = 3;
  EXPECT_DOUBLE_EQ(pareto_factor(o, 0), 0.5);
  EXPECT_DOUBLE_EQ(pareto_factor(o, 1), 1.0);
  EXPECT_DOUBLE_EQ(pareto_factor(o, 2), 1.5);
  o.levels = 1;
  EXPECT_DOUBLE_EQ(pareto_factor(o, 0), 0.5);
}

// ---------------------------------------------------------------- run_optimize

OptimizeOptions small_optimize_options() {
  OptimizeOptions o;
  o.params = parse_variable_requests("gains.C1=1:9,gains.C2", Config{}, {});
  o.set.scenarios = {"horizontal", "horizontal"};  // kept once
  o.set.random = 1;
  o.set.validate = 2;
  o.search.algorithm = "LN_COBYLA";
  o.search.budget = 6;
  o.seed = 4;
  return o;
}

class optimize_run : public testing_support::VarpCommandTest {};

TEST_F(optimize_run, StartsAtTheBaseStaysWithinBudgetAndBoundsAndWritesWhatTheCommandWrites) {
  const OptimizeOptions o = small_optimize_options();
  Config base;
  engine::Context ctx(2);
  const OptimizeResult r = run_optimize(o, base, ctx);
  ASSERT_EQ(r.set.flights.size(), 2u);  // horizontal and horizontal/rand0
  EXPECT_EQ(r.set.held_out.size(), 2u);
  ASSERT_FALSE(r.history.empty());
  EXPECT_LE(r.history.size(), o.search.budget);
  EXPECT_EQ(r.history[0].phase, "start");
  EXPECT_EQ(r.start().x, (std::vector<double>{base.gains.C1, base.gains.C2}));
  for (const auto& h : r.history) {
    for (std::size_t j = 0; j < r.variables.size(); ++j) {
      EXPECT_GE(h.e.x[j], r.variables[j].lo);
      EXPECT_LE(h.e.x[j], r.variables[j].hi);
    }
    // Each evaluation is the aggregate of its own flights.
    EXPECT_EQ(aggregate(h.e.x, h.e.flights, o.objective, base.vehicle.w_min).objective, h.e.objective);
  }
  EXPECT_EQ(r.best, best_row(r.history));
  EXPECT_LE(r.best_evaluation().objective, r.start().objective);
  EXPECT_EQ(r.validation.best.size(), 2u);

  write_optimize(r, {"optimize", {"varp", "optimize"}, {}}, path("api"));
  const auto cli = run("optimize --params gains.C1=1:9,gains.C2 --scenarios horizontal,horizontal --random 1 "
                       "--validate 2 --algorithm LN_COBYLA --budget 6 --seed 4 --jobs 1 --quiet --out cli");
  ASSERT_EQ(cli.code, 0) << cli.err;
  for (const char* f : {"history.csv", "best.ini", "best_flights.csv", "validation.csv", "validation.md"})
    EXPECT_EQ(file(std::string("api/") + f), file(std::string("cli/") + f)) << f;
}

// A law that refuses every C1 but the start's: the first point NLopt proposes throws inside its
// callback.
std::unique_ptr<System> (*double_varp_make)(const Config&) = nullptr;
std::unique_ptr<System> picky_law(const Config& cfg) {
  if (cfg.gains.C1 != Gains{}.C1) throw std::runtime_error("picky law: C1 must stay at its default");
  return double_varp_make(cfg);
}

TEST(optimize_api, AnEvaluationThatThrowsInsideNloptStopsTheRunWithItsOwnError) {
  double_varp_make = find_law("double-varp")->make;
  if (!find_law("test-picky")) register_law({"test-picky", "refuses C1 != 4", &picky_law});
  // Each flight is its catalog scenario with the overrides (base gives the start point only).
  const auto picky = [](Config& c) { c.controller.law = "test-picky"; };
  Config base;
  picky(base);
  OptimizeOptions o = small_optimize_options();
  o.set.random = 0;
  o.set.validate = 0;
  o.set.overrides = picky;
  engine::Context ctx(1);
  try {
    run_optimize(o, base, ctx);
    FAIL() << "the run ended normally";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "picky law: C1 must stay at its default");
  }
}

TEST(optimize_api, OptionsOutOfRangeAreRefusedNamingTheFlag) {
  const auto message = [](OptimizeOptions o) {
    try {
      check_optimize_options(o);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  OptimizeOptions o;
  EXPECT_EQ(message(o), "no error");
  o.search.budget = 0;
  EXPECT_EQ(message(o), "--budget: must be at least 1 evaluation, got 0");
  o = {};
  o.pareto.levels = 2;
  o.pareto.budget = 0;
  EXPECT_EQ(message(o), "--pareto-budget: must be at least 1 evaluation");
  o = {};
  o.pareto.lo = 2.0;
  o.pareto.hi = 1.5;
  EXPECT_EQ(message(o), "--pareto-range: need 0 < LO <= HI, got '2:1.5'");
  o = {};
  o.set.validate = kMaxRandom + 1;
  EXPECT_EQ(message(o), "--validate: at most 100000 flights");
  o = {};
  o.search.algorithm = "LN_NELDERMEAD";
  EXPECT_NE(message(o).find("--algorithm: unknown algorithm 'LN_NELDERMEAD' (valid: GN_ISRES+LN_COBYLA"),
            std::string::npos);
}

}  // namespace
}  // namespace varp
