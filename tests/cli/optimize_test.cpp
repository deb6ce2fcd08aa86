// `varp optimize`: the rotor-limit constraints are exact, the search improves a poor start and
// repairs an infeasible one, its history repeats for a seed and any --jobs, best.ini flies what the
// search saw, and bad options are refused before anything is flown.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "varp/sim/flight.hpp"
#include "varp/sim/flight_limits.hpp"
#include "json_number.hpp"
#include "run_varp.hpp"
#include "varp/lie/so3.hpp"
#include "varp/model/vehicle.hpp"

namespace varp {
namespace {

using testing_support::VarpCommandTest;
namespace fs = std::filesystem;

using testing_support::lines;

using testing_support::fields;

/// A CSV file as rows of name -> text.
std::vector<std::map<std::string, std::string>> table(const std::string& text) {
  const auto ls = lines(text);
  std::vector<std::map<std::string, std::string>> rows;
  if (ls.empty()) return rows;
  const auto header = fields(ls[0]);
  for (std::size_t i = 1; i < ls.size(); ++i) {
    const auto f = fields(ls[i]);
    std::map<std::string, std::string> r;
    for (std::size_t k = 0; k < header.size() && k < f.size(); ++k) r[header[k]] = f[k];
    rows.push_back(r);
  }
  return rows;
}

double d(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

using testing_support::json_number;

bool json_true(const std::string& json, const std::string& key) {
  const std::size_t k = json.find("\"" + key + "\":");
  return k != std::string::npos && json.compare(k + key.size() + 4, 4, "true") == 0;
}

// ---------------------------------------------------------------- the constraints

Vec4 speeds2(double a, double b, double c, double e) { return Vec4(a, b, c, e); }

TEST(flight_limits, BandViolationIsTheWorstSignedMarginOfAHandBuiltTrajectory) {
  FlightLimits L;
  EXPECT_TRUE(L.empty());
  // Band [100, 500] rad/s. Instant 1: speeds 200, 300, 400, 450: margins -100, -200, -100, -50.
  L.add_rotors(speeds2(200.0 * 200.0, 300.0 * 300.0, 400.0 * 400.0, 450.0 * 450.0), 100.0, 500.0);
  EXPECT_DOUBLE_EQ(L.band_violation, -50.0);
  EXPECT_DOUBLE_EQ(L.min_w2, 200.0 * 200.0);
  // Instant 2: one rotor at 520 rad/s, 20 above w_max.
  L.add_rotors(speeds2(520.0 * 520.0, 300.0 * 300.0, 300.0 * 300.0, 300.0 * 300.0), 100.0, 500.0);
  EXPECT_DOUBLE_EQ(L.band_violation, 20.0);
  // Instant 3: an unrealizable w^2 = -400 is the signed speed -20: 120 below w_min.
  L.add_rotors(speeds2(-400.0, 300.0 * 300.0, 300.0 * 300.0, 300.0 * 300.0), 100.0, 500.0);
  EXPECT_DOUBLE_EQ(L.band_violation, 120.0);
  EXPECT_DOUBLE_EQ(L.min_w2, -400.0);
  // A stopped flight's NaN outputs do not enter.
  const double nan = std::nan("");
  L.add_rotors(speeds2(nan, nan, nan, nan), 100.0, 500.0);
  EXPECT_DOUBLE_EQ(L.band_violation, 120.0);
  EXPECT_DOUBLE_EQ(L.min_w2, -400.0);
  EXPECT_FALSE(L.empty());
}

TEST(flight_limits, SignedSpeedIsContinuousThroughZero) {
  // The margin w_min - s must not jump where w^2 changes sign (NLopt needs a continuous constraint).
  EXPECT_NEAR(FlightLimits::signed_speed(1e-12), FlightLimits::signed_speed(-1e-12), 3e-6);
  EXPECT_DOUBLE_EQ(FlightLimits::signed_speed(-4.0), -2.0);
  EXPECT_DOUBLE_EQ(FlightLimits::signed_speed(9.0), 3.0);
}

TEST(flight_limits, MinR33IsTheCosineOfTheLargestTilt) {
  FlightLimits L;
  for (const double tilt : {0.1, 0.7, 0.3}) L.add_attitude(so3::Exp(Vec3(tilt, 0.0, 0.0)));
  EXPECT_NEAR(L.min_r33, std::cos(0.7), 1e-15);
}

class optimize_command : public VarpCommandTest {};

TEST_F(optimize_command, HoverFlightMarginsAreTheClosedFormOfTheHoverSpeed) {
  // Start at the target, at rest: every allocated speed is the hover speed sqrt(m g / (2 b)) at
  // every instant (3048 rpm, docs/model.md), so the margins are closed forms.
  // (`varp simulate` refuses this flight, which measures nothing else: fly it in-process.)
  Config c;
  c.sim.tf = 5.0;
  const Summary s = run_flight(c);
  const VehicleParams v;
  const double wh = std::sqrt(v.mass * v.g / (2.0 * v.b));
  EXPECT_NEAR(wh, 3048.0 * 2.0 * so3::kPi / 60.0, 0.05);
  EXPECT_NEAR(s.limits.band_violation, std::max(v.w_min - wh, wh - v.w_max), 1e-9);
  EXPECT_NEAR(s.limits.min_w2, wh * wh, 1e-7);
  EXPECT_DOUBLE_EQ(s.limits.min_r33, 1.0);
  EXPECT_DOUBLE_EQ(s.itae, 0.0);
}

TEST_F(optimize_command, StartRowConstraintsAggregateTheFlightsWorstCase) {
  // history.csv's first row is the start point: its c_band is the max of the flights'
  // band_violation and c_w2 is -min(min_w2) / w_min^2, as `varp simulate` reports them.
  ASSERT_EQ(run("optimize --scenarios above,horizontal --budget 1 --validate 0 --quiet --out o").code, 0);
  const auto h = table(file("o/history.csv"));
  ASSERT_EQ(h.size(), 1u);
  double band = -1e300, w2 = 1e300;
  for (const char* sc : {"above", "horizontal"}) {
    ASSERT_EQ(run(std::string("simulate --scenario ") + sc + " --quiet --out " + sc).code, 0);
    const std::string s = file(std::string(sc) + "/summary.json");
    band = std::max(band, json_number(s, "band_violation"));
    w2 = std::min(w2, json_number(s, "min_w2"));
  }
  EXPECT_EQ(d(h[0].at("c_band")), band);
  EXPECT_DOUBLE_EQ(d(h[0].at("c_w2")), -w2 / (100.0 * 100.0));
  EXPECT_EQ(h[0].at("phase"), "start");
}

// ---------------------------------------------------------------- the search

const char* kSmall = "optimize --scenarios above,horizontal --budget 40 --validate 2 --quiet";

TEST_F(optimize_command, ImprovesAPoorFeasibleStartWithinBounds) {
  // Slow gains (C1 = 1, C2 = 0.004): feasible, but far from the fastest arrival.
  const auto r = run(std::string(kSmall) + " --gains.C1=1 --gains.C2=0.004 --out o");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string s = file("o/summary.json");
  EXPECT_TRUE(json_true(s, "start_feasible"));
  EXPECT_TRUE(json_true(s, "feasible"));
  EXPECT_LT(json_number(s, "best_objective"), 0.9 * json_number(s, "start_objective"));
  const auto h = table(file("o/history.csv"));
  ASSERT_LE(h.size(), 40u);
  ASSERT_GE(h.size(), 10u);
  double best = 1e300;
  for (const auto& row : h) {
    // Every point within the default bounds of README "Optimisation".
    EXPECT_GE(d(row.at("gains.C1")), 0.2);
    EXPECT_LE(d(row.at("gains.C1")), 40.0);
    EXPECT_GE(d(row.at("gains.C2")), 1e-3);
    EXPECT_LE(d(row.at("gains.C2")), 0.5);
    // feasible iff every constraint <= 0; best_objective the running minimum over feasible rows.
    const bool all_le0 = d(row.at("c_band")) <= 0 && d(row.at("c_w2")) <= 0 && d(row.at("c_r33")) <= 0 &&
                         d(row.at("c_stopped")) <= 0;
    EXPECT_EQ(row.at("feasible"), all_le0 ? "1" : "0");
    if (all_le0) best = std::min(best, d(row.at("objective")));
    EXPECT_EQ(d(row.at("best_objective")), best);
    // objective = time term + effort term, each its weight times the aggregate.
    EXPECT_NEAR(d(row.at("objective")), d(row.at("time_term")) + d(row.at("effort_term")), 1e-9);
    EXPECT_NEAR(d(row.at("effort_term")), 10.0 * d(row.at("effort")), 1e-9);
  }
  EXPECT_EQ(best, json_number(s, "best_objective"));
}

TEST_F(optimize_command, InfeasibleStartBecomesFeasible) {
  // w_max = 360 rad/s: the default gains' allocation reaches ~371 rad/s on `above`.
  const auto r = run(std::string(kSmall) + " --vehicle.w_max=360 --out o");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string s = file("o/summary.json");
  EXPECT_FALSE(json_true(s, "start_feasible"));
  EXPECT_TRUE(json_true(s, "feasible"));
  EXPECT_LE(json_number(s, "c_band"), 0.0);
  const auto h = table(file("o/history.csv"));
  EXPECT_GT(d(h.front().at("c_band")), 0.0);
}

TEST_F(optimize_command, SameSeedSameHistoryAndAnyJobCount) {
  const std::string a = "optimize --scenarios above,horizontal --budget 25 --validate 0 --quiet "
                        "--algorithm GN_ISRES";
  ASSERT_EQ(run(a + " --seed 3 --jobs 1 --out s3a").code, 0);
  ASSERT_EQ(run(a + " --seed 3 --jobs 2 --out s3b").code, 0);
  ASSERT_EQ(run(a + " --seed 4 --jobs 2 --out s4").code, 0);
  const std::string h3 = file("s3a/history.csv");
  EXPECT_FALSE(h3.empty());
  EXPECT_EQ(h3, file("s3b/history.csv"));
  EXPECT_EQ(file("s3a/best.ini"), file("s3b/best.ini"));
  EXPECT_NE(h3, file("s4/history.csv"));  // ISRES is stochastic: the seed matters
}

TEST_F(optimize_command, OneAndTwoMpiRanksGiveTheSameHistory) {
#ifndef VARP_HAVE_MPI
  GTEST_SKIP() << "varp built without MPI";
#endif
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun not on PATH";
  const std::string mpi = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe";
  const std::string a = "optimize --scenarios above,horizontal,vertical --budget 12 --validate 3 --quiet --jobs 1";
  const auto r1 = run(a + " --out r1", mpi + " -np 1");
  ASSERT_EQ(r1.code, 0) << r1.err;
  const auto r2 = run(a + " --out r2", mpi + " -np 2");
  ASSERT_EQ(r2.code, 0) << r2.err;
  for (const char* f : {"history.csv", "best.ini", "best_flights.csv", "validation.csv"})
    EXPECT_EQ(file(std::string("r1/") + f), file(std::string("r2/") + f)) << f;
}

TEST_F(optimize_command, BestIniFliesWhatTheSearchRecorded) {
  ASSERT_EQ(run(std::string(kSmall) + " --out o").code, 0);
  const auto flights = table(file("o/best_flights.csv"));
  ASSERT_EQ(flights.size(), 2u);
  for (const auto& f : flights) {
    const std::string sc = f.at("scenario");
    const auto r = run("simulate --scenario " + sc + " --config o/best.ini --quiet --out sim-" + sc);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string s = file("sim-" + sc + "/summary.json");
    EXPECT_EQ(json_number(s, "integrated_effort"), d(f.at("effort"))) << sc;
    EXPECT_EQ(json_number(s, "band_violation"), d(f.at("band_violation"))) << sc;
    if (f.at("met_target") == "1") {
      EXPECT_EQ(json_number(s, "time_to_target"), d(f.at("time"))) << sc;
    }
  }
  // The validation compares the start and the best on the same held-out flights.
  const auto v = table(file("o/validation.csv"));
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v[0].at("seed"), v[2].at("seed"));
  EXPECT_EQ(v[0].at("gains"), "start");
  EXPECT_EQ(v[2].at("gains"), "best");
  EXPECT_NE(file("o/optimize.md").find("Validation"), std::string::npos);
}

TEST_F(optimize_command, ParetoPointsAreFeasibleAndWithinTheirEffortBound) {
  const auto r = run(std::string(kSmall) + " --pareto 3 --pareto-budget 12 --pareto-range 0.6:1.2 --out o");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto p = table(file("o/pareto.csv"));
  ASSERT_GE(p.size(), 1u);
  const auto h = table(file("o/history.csv"));
  for (const auto& pt : p) {
    EXPECT_LE(d(pt.at("effort")), d(pt.at("effort_bound")));
    const auto& row = h.at(static_cast<std::size_t>(std::stoul(pt.at("eval")) - 1));
    EXPECT_EQ(row.at("feasible"), "1");
    EXPECT_EQ(row.at("phase"), "pareto" + pt.at("level"));
  }
}

TEST_F(optimize_command, EveryAlgorithmReturnsAFeasiblePointNoWorseThanTheStart) {
  for (const char* a : {"LN_COBYLA", "AUGLAG/LN_SBPLX", "AUGLAG/LN_BOBYQA", "AUGLAG/GN_DIRECT_L",
                        "AUGLAG/GN_CRS2_LM"}) {
    std::string dir = std::string("o-") + a;
    std::replace(dir.begin(), dir.end(), '/', '_');
    const auto r = run("optimize --scenarios horizontal --budget 15 --validate 0 --quiet --algorithm " +
                       std::string(a) + " --out " + dir);
    ASSERT_EQ(r.code, 0) << a << ": " << r.err;
    const std::string s = file(dir + "/summary.json");
    EXPECT_TRUE(json_true(s, "feasible")) << a;
    EXPECT_LE(json_number(s, "best_objective"), json_number(s, "start_objective")) << a;
    EXPECT_LE(table(file(dir + "/history.csv")).size(), 15u) << a;
  }
}

// ---------------------------------------------------------------- bad input

struct BadCase {
  const char* args;
  const char* message;
};

TEST_F(optimize_command, BadOptionsAreRefusedBeforeAnythingIsWritten) {
  const BadCase cases[] = {
      {"--algorithm GN_FOO", "--algorithm: unknown algorithm 'GN_FOO' (valid: GN_ISRES+LN_COBYLA, GN_ISRES, "
                             "LN_COBYLA, AUGLAG/LN_SBPLX"},
      {"--params gains.C1=5:1", "--params: gains.C1: the lower bound 5 exceeds the upper bound 1"},
      {"--params gains.C1=5:10", "--params: gains.C1: the start value 4"},
      {"--params controller.law", "--params: 'controller.law' is not a number parameter"},
      {"--params gains.C9", "--params: unknown parameter 'gains.C9'"},
      {"--params gains.C1=a:3", "--params: gains.C1 lower bound: expected a number, got 'a'"},
      {"--budget 0", "--budget: must be at least 1 evaluation, got 0"},
      {"--scenarios none", "--scenarios: the scenario set is empty"},
      {"--scenarios above,nowhere", "--scenarios: unknown scenario 'nowhere'"},
      {"--aggregate median", "--aggregate: expected mean or worst, got 'median'"},
      {"--gains.C1=abc", "--gains.C1: expected a number, got 'abc'"},
  };
  for (const auto& c : cases) {
    const auto r = run(std::string("optimize --quiet --out o ") + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(path("o"))) << c.args;
  }
}

}  // namespace
}  // namespace varp
