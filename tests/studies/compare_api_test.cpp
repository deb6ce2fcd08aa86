// The comparison study through its C++ API (studies/compare/compare.hpp): typed rows and their
// codec, the per-law aggregation, the success rule per plant, the flights and the refusals, the
// markdown, and the files of write_compare (the same as the binary's).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "run_varp.hpp"
#include "varp/model/random.hpp"
#include "varp/sim/config.hpp"
#include "varp/studies/compare/compare.hpp"

namespace varp {
namespace {

using studies::CompareFlight;
using studies::CompareOptions;
using studies::CompareRow;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

/// A row with the given law and metrics (the others at fixed values).
CompareRow compare_row(const std::string& law, std::optional<double> ttt, double distance,
                       bool success = true) {
  CompareRow r;
  r.law = law;
  r.flight = r.scenario = "horizontal";
  r.time_to_target = ttt;
  r.final_distance = distance;
  r.peak_effort = 2.0 * distance;
  r.integrated_effort = 3.0 * distance;
  r.max_tilt_deg = 10.0 * distance;
  r.saturation_time = {0.0, distance, 0.5 * distance, 0.0};
  r.max_torque_error = 0.1 * distance;
  r.success = success;
  return r;
}

TEST(CompareRow, RoundTripsThroughItsTextExactly) {
  Summary s;
  s.status = FlightStatus::diverged;
  s.time_to_target = 0.1 + 0.2;  // a number without a short decimal form
  s.final_distance = 1.0 / 3.0;
  s.peak_effort = 1e-300;
  s.integrated_effort = -0.0;
  s.max_tilt_deg = 89.99999999999999;
  s.saturation_time = {0.01, 0.0, 2.5, 1e6};
  s.max_torque_error = 3.0e-17;
  s.max_thrust_error = 12345.678;
  s.realizable = false;
  s.t_end = 32.79;
  s.reason = "a \"quoted\", comma\nand a line break";
  const CompareFlight f{"horizontal/mc3", "horizontal", true, Config{}};
  const CompareRow r = CompareRow::of(law_names().front(), f, s, Success::met_target);
  const std::string text = r.to_text();
  EXPECT_EQ(text.find('\n'), std::string::npos);
  EXPECT_EQ(CompareRow::from_text(text), r);
  EXPECT_EQ(CompareRow::from_text(text).to_text(), text);
  // As compare.csv holds it: quoted, inner quotes doubled, the line break a space.
  EXPECT_EQ(r.reason, "\"a \"\"quoted\"\", comma and a line break\"");
  EXPECT_EQ(text.substr(text.size() - r.reason.size() - 1), "," + r.reason);
  EXPECT_EQ(r.max_saturation_time(), 1e6);
  EXPECT_FALSE(r.success);  // diverged: not ok
}

TEST(CompareRow, AReasonWithOnlyALineBreakStaysQuotedAcrossTheRoundTrip) {
  Summary s;
  s.status = FlightStatus::integrator_failure;
  s.reason = "first line\nsecond line";  // quoted in compare.csv for its line break alone
  const CompareFlight f{"vertical", "vertical", false, Config{}};
  const CompareRow r = CompareRow::of("l", f, s, Success::met_target);
  const std::string text = r.to_text();
  const std::string quoted = ",\"first line second line\"";
  ASSERT_GE(text.size(), quoted.size());
  EXPECT_EQ(text.substr(text.size() - quoted.size()), quoted);
  EXPECT_EQ(CompareRow::from_text(text).to_text(), text);  // not unquoted on the way back
}

TEST(CompareRow, HasOneFieldPerHeaderColumnBeforeTheReason) {
  const CompareRow r = compare_row("x", 4.0, 0.5);
  const auto header = testing_support::fields(studies::compare_row_header());
  EXPECT_EQ(testing_support::fields(r.to_text()).size(), header.size());  // reason "" has no comma
  EXPECT_EQ(header.front(), "law");
  EXPECT_EQ(header.back(), "reason");
}

TEST(CompareRow, RefusesATruncatedRow) {
  EXPECT_THROW(CompareRow::from_text("double-varp,horizontal,horizontal,1,ok"), std::runtime_error);
}

TEST(CompareSuccess, TheIdealPlantAlsoRequiresRealizableRotorSpeeds) {
  EXPECT_EQ(studies::compare_success_rule("ideal"), Success::met_target_within_limits);
  EXPECT_EQ(studies::compare_success_rule("rotors"), Success::met_target);
  Summary s;
  s.time_to_target = 7.5;
  s.realizable = false;  // settled, but the allocation left the band
  const CompareFlight f{"horizontal", "horizontal", false, Config{}};
  EXPECT_TRUE(CompareRow::of("l", f, s, studies::compare_success_rule("rotors")).success);
  const CompareRow ideal = CompareRow::of("l", f, s, studies::compare_success_rule("ideal"));
  EXPECT_FALSE(ideal.success);
  EXPECT_TRUE(ideal.met_target);
  s.time_to_target.reset();
  s.realizable = true;
  EXPECT_FALSE(CompareRow::of("l", f, s, Success::met_target).met_target);  // not settled
}

TEST(CompareAggregate, MediansOfOddAndEvenCountsAndTimeToTargetOverSettledFlightsOnly) {
  std::vector<CompareRow> rows{compare_row("a", 5.0, 3.0), compare_row("b", 100.0, 100.0),
                               compare_row("a", std::nullopt, 1.0, false), compare_row("a", 7.0, 2.0),
                               compare_row("b", 50.0, 40.0)};
  const auto a = studies::aggregate_law("a", rows);
  EXPECT_EQ(a.law, "a");
  EXPECT_EQ(a.flights, 3u);
  EXPECT_EQ(a.successes, 2u);
  EXPECT_EQ(a.time_to_target, 6.0);  // (5 + 7) / 2: the unsettled flight does not count
  EXPECT_EQ(a.final_distance, 2.0);  // middle of 1, 2, 3
  EXPECT_EQ(a.peak_effort, 4.0);
  EXPECT_EQ(a.integrated_effort, 6.0);
  EXPECT_EQ(a.max_tilt_deg, 20.0);
  EXPECT_EQ(a.saturation_time, 2.0);  // each row's max over its rotors
  EXPECT_DOUBLE_EQ(*a.max_torque_error, 0.2);
  const auto b = studies::aggregate_law("b", rows);
  EXPECT_EQ(b.flights, 2u);
  EXPECT_EQ(b.final_distance, 70.0);  // (40 + 100) / 2
  EXPECT_EQ(b.time_to_target, 75.0);
  // The order of the rows does not matter.
  std::mt19937 g(3);
  for (int i = 0; i < 5; ++i) {
    std::shuffle(rows.begin(), rows.end(), g);
    const auto s = studies::aggregate_law("a", rows);
    EXPECT_EQ(s.final_distance, a.final_distance);
    EXPECT_EQ(s.time_to_target, a.time_to_target);
    EXPECT_EQ(s.successes, a.successes);
  }
}

TEST(CompareAggregate, ALawWithoutRowsOrSettledFlightsHasNoMedian) {
  const std::vector<CompareRow> rows{compare_row("a", std::nullopt, 1.0, false)};
  const auto none = studies::aggregate_law("z", rows);
  EXPECT_EQ(none.flights, 0u);
  EXPECT_FALSE(none.final_distance.has_value());
  const auto a = studies::aggregate_law("a", rows);
  EXPECT_EQ(a.successes, 0u);
  EXPECT_FALSE(a.time_to_target.has_value());
  EXPECT_EQ(a.final_distance, 1.0);
}

TEST(CompareOptionsCheck, RefusesUnknownLawsPlantsAndScenariosNamingTheOption) {
  CompareOptions o;
  o.laws = {law_names().front(), "pid"};
  const auto check = [&] { studies::check_compare_options(o); };
  const auto flights = [&] { studies::compare_flights(o); };
  EXPECT_EQ(error_of(check).rfind("--laws: unknown control law 'pid' (valid: ", 0), 0u);
  o.laws.clear();
  EXPECT_EQ(error_of(check).rfind("--laws: no law given", 0), 0u);
  o.laws = {law_names()[0], law_names()[1], law_names()[0]};  // each law's rows are found by name
  EXPECT_EQ(error_of(check), "--laws: '" + law_names()[0] + "' given twice");
  o = CompareOptions{};
  o.scenarios = {"vertical", "above", "vertical"};
  EXPECT_EQ(error_of(check), "--scenarios: 'vertical' given twice");
  o = CompareOptions{};
  o.plant = "wind";
  EXPECT_EQ(error_of(check), "--plant: unknown plant 'wind' (valid: ideal, rotors)");
  o = CompareOptions{};
  o.montecarlo = 1000001;
  EXPECT_EQ(error_of(check), "--montecarlo: at most 1000000 flights");
  o.montecarlo = 1000000;
  EXPECT_EQ(error_of(check), "");
  o = CompareOptions{};
  o.scenarios = {"horizontal", "nowhere"};
  EXPECT_EQ(error_of(flights).rfind("--scenarios: unknown scenario 'nowhere'", 0), 0u);
  o.scenarios.clear();
  EXPECT_EQ(error_of(flights), "--scenarios: no flight to fly (none, and --montecarlo 0)");
  o.montecarlo = 1;
  o.montecarlo_scenario = "nope";
  EXPECT_EQ(error_of(flights).rfind("--montecarlo-scenario: unknown scenario 'nope'", 0), 0u);
}

TEST(CompareFlights, CatalogScenariosThenRandomFlightsWithOverridesPlantAndDerivedSeeds) {
  CompareOptions o;
  o.plant = "ideal";
  o.scenarios = {"vertical", "horizontal"};
  o.montecarlo = 3;
  o.montecarlo_scenario = "above";
  o.seed = 11;
  o.overrides = [](Config& c) { c.sim.tf = 3.0; };
  const auto flights = studies::compare_flights(o);
  ASSERT_EQ(flights.size(), 5u);
  EXPECT_EQ(flights[0].name, "vertical");
  EXPECT_EQ(flights[1].name, "horizontal");
  EXPECT_EQ(flights[1].cfg.scenario, "horizontal");
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& f = flights[2 + i];
    EXPECT_EQ(f.name, "above/mc" + std::to_string(i));
    EXPECT_EQ(f.scenario, "above");
    EXPECT_TRUE(f.random);
    EXPECT_TRUE(f.cfg.init.random);
    EXPECT_EQ(f.cfg.sim.seed, derive_seed(11, i));
  }
  for (const auto& f : flights) {
    EXPECT_EQ(f.cfg.sim.tf, 3.0);  // the overrides win over the catalog
    EXPECT_EQ(f.cfg.controller.plant, "ideal");
  }
  EXPECT_FALSE(flights[0].random);
  EXPECT_FALSE(flights[0].cfg.init.random);
  EXPECT_EQ(studies::compare_base(o).sim.tf, 3.0);
  EXPECT_EQ(studies::compare_base(o).controller.plant, "ideal");
  EXPECT_EQ(studies::compare_base(o).scenario, "");
}

TEST(CompareFlights, ValidationNamesTheOffendingParameter) {
  CompareOptions o;
  o.scenarios = {"horizontal"};
  o.overrides = [](Config& c) { c.gains.kappa = -1.0; };
  EXPECT_EQ(error_of([&] { studies::validate_compare(o, studies::compare_flights(o)); })
                .rfind("--gains.kappa: must be non-negative", 0),
            0u);
}

TEST(CompareWarning, OnlyForTheRotorsPlantWithMotorLagAndThePaperSpinSigns) {
  CompareOptions o;
  o.overrides = [](Config& c) {
    c.vehicle.motor_tau = 0.05;
    c.vehicle.rotor_spin = RotorSpin::paper;
  };
  EXPECT_NE(studies::compare_warning(o).find("vehicle.rotor_spin=paper"), std::string::npos);
  o.plant = "ideal";
  EXPECT_EQ(studies::compare_warning(o), "");
  o.plant = "rotors";
  o.overrides = [](Config& c) { c.vehicle.rotor_spin = RotorSpin::paper; c.vehicle.motor_tau = 0.0; };
  EXPECT_EQ(studies::compare_warning(o), "");
}

/// A result by hand (no flights flown) for the markdown.
studies::CompareResult two_laws_result(const std::string& plant) {
  studies::CompareResult r;
  r.options.laws = {"a", "b"};
  r.options.plant = plant;
  r.options.montecarlo = 1;
  r.base.controller.plant = plant;
  r.flights = {{"vertical", "vertical", false, Config{}}, {"vertical/mc0", "vertical", true, Config{}}};
  r.rows = {compare_row("a", 12.3456, 1.0), compare_row("a", std::nullopt, 2.0, false),
            compare_row("b", 1.0, 1.0), compare_row("b", 2.0, 1.0)};
  r.rows[3].status = FlightStatus::integrator_failure;
  for (const auto& l : r.options.laws) r.laws.push_back(studies::aggregate_law(l, r.rows));
  return r;
}

TEST(CompareMarkdown, CellsShowTimesUnsettledFlightsAndStoppedStatuses) {
  const std::string md = studies::compare_markdown(two_laws_result("rotors"));
  EXPECT_NE(md.find("Plant: rotors (band [100, 500] rad/s"), std::string::npos) << md;
  EXPECT_NE(md.find("2 flights per law (1 catalog scenarios, 1 random-initial-condition flights)."),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("of the final target.\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| a | 1/2 | 12.35 | 1.5 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| vertical | 12.35 | 1 |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| vertical/mc0 | - | integrator_failure |\n"), std::string::npos) << md;
  const std::string ideal = studies::compare_markdown(two_laws_result("ideal"));
  EXPECT_NE(ideal.find("Plant: ideal. "), std::string::npos) << ideal;
  EXPECT_NE(ideal.find("of the final target, with realizable rotor speeds.\n"), std::string::npos) << ideal;
}

class CompareRun : public testing_support::VarpCommandTest {};

CompareOptions small_compare_options() {
  CompareOptions o;
  o.laws = {law_names()[0], law_names().back()};
  o.scenarios = {"vertical"};
  o.montecarlo = 2;
  o.seed = 5;
  o.overrides = [](Config& c) { c.sim.tf = 10.0; };  // long enough for geometric-se3 to settle
  return o;
}

TEST_F(CompareRun, RowsAreLawMajorWithTheDocumentedSuccessAndDoNotDependOnThreads) {
  const CompareOptions o = small_compare_options();
  engine::Context one(1), three(3);
  const auto r = studies::run_compare(o, one);
  ASSERT_EQ(r.flights.size(), 3u);
  ASSERT_EQ(r.rows.size(), 6u);
  std::size_t successes = 0;
  for (std::size_t l = 0; l < 2; ++l)
    for (std::size_t k = 0; k < 3; ++k) {
      const CompareRow& row = r.row(l, k);
      EXPECT_EQ(row.law, o.laws[l]);
      EXPECT_EQ(row.flight, r.flights[k].name);
      EXPECT_EQ(row.success, row.status == FlightStatus::ok && row.time_to_target.has_value());
      EXPECT_LE(row.t_end, 10.0);
      successes += row.success;
    }
  EXPECT_EQ(r.successes, successes);
  EXPECT_GT(successes, 0u);
  EXPECT_LT(successes, 6u);
  ASSERT_EQ(r.laws.size(), 2u);
  EXPECT_EQ(r.laws[0].successes + r.laws[1].successes, successes);
  EXPECT_EQ(studies::run_compare(o, three).rows, r.rows);
}

TEST_F(CompareRun, OnTheIdealPlantASettledFlightWithUnrealizableSpeedsIsNoSuccess) {
  CompareOptions o;
  o.laws = {law_names().back()};
  o.plant = "ideal";
  o.scenarios.clear();
  o.montecarlo = 4;
  o.seed = 3;
  o.overrides = [](Config& c) { c.sim.tf = 10.0; };
  engine::Context ctx(2);
  const auto r = studies::run_compare(o, ctx);
  std::size_t settled_unrealizable = 0;
  for (const auto& row : r.rows) {
    EXPECT_EQ(row.success, row.met_target && row.realizable) << row.to_text();
    settled_unrealizable += row.met_target && !row.realizable;
  }
  EXPECT_GT(settled_unrealizable, 0u) << "the case the rule is about";
}

TEST_F(CompareRun, WritesTheBinarysFilesAndTrajectoriesOfTheCatalogFlightsOnly) {
  CompareOptions o = small_compare_options();
  o.trajectories = true;
  engine::Context ctx(2);
  const auto r = studies::run_compare(o, ctx);
  const auto written = studies::write_compare(r, engine::RunRecord{"compare", {"varp", "compare"}, {}},
                                              path("api") / "");
  EXPECT_EQ(written, path("api"));  // the directory, without the trailing separator it was given
  for (const auto& f : studies::compare_files(o)) EXPECT_TRUE(std::filesystem::exists(path("api") / f)) << f;
  for (const auto& law : o.laws) {
    EXPECT_TRUE(std::filesystem::is_regular_file(path("api/flights/vertical") / law / "trajectory.csv"))
        << law;
    EXPECT_FALSE(std::filesystem::exists(path("api/flights/horizontal"))) << "random flights: table only";
  }
  const auto cli = run("compare --laws " + o.laws[0] + "," + o.laws[1] +
                       " --scenarios vertical --montecarlo 2 --seed 5 --sim.tf=10 --quiet --out cli");
  ASSERT_EQ(cli.code, 0) << cli.err;
  EXPECT_EQ(file("api/compare.csv"), file("cli/compare.csv"));
  EXPECT_EQ(file("api/compare.md"), file("cli/compare.md"));
  EXPECT_EQ(file("api/config.ini"), file("cli/config.ini"));
}

}  // namespace
}  // namespace varp
