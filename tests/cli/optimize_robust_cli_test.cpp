// `varp optimize --robust K`: a small robust run writes the robust section of optimize.md and
// summary.json, mismatches.csv and robust.csv with numbers that agree with each other, and bad
// robust options are refused naming the option, before anything is written.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "json_number.hpp"
#include "run_varp.hpp"

namespace varp {
namespace {

using testing_support::fields;
using testing_support::json_number;
using testing_support::lines;

class optimize_robust_cli : public testing_support::VarpCommandTest {};

const std::string kSmallRobustRun =
    "optimize --scenarios above --sim.tf=20 --params gains.Ceta --algorithm LN_COBYLA --budget 6 --jobs 2 ";

/// The number of `key` inside the object `object` of summary.json's "robust".
double robust_number(const std::string& json, const std::string& object, const std::string& key) {
  const std::size_t r = json.find("\"robust\":");
  if (r == std::string::npos) return std::nan("");
  const std::size_t o = object.empty() ? r : json.find("\"" + object + "\":", r);
  return o == std::string::npos ? std::nan("") : json_number(json.substr(o), key);
}

double robust_cell(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

TEST_F(optimize_robust_cli, WritesTheRobustSectionWithConsistentNumbers) {
  const auto r = run(kSmallRobustRun + "--validate 2 --robust 3 --robust-quantile 0.5 --out o");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string md = file("o/optimize.md"), json = file("o/summary.json");
  ASSERT_NE(md.find("## Robustness"), std::string::npos) << md;
  EXPECT_NE(md.find("3 model mismatches"), std::string::npos) << md;
  EXPECT_NE(md.find("| nominal best | best (robust) |"), std::string::npos) << md;
  EXPECT_EQ(robust_number(json, "", "mismatches"), 3.0);
  EXPECT_EQ(robust_number(json, "", "quantile"), 0.5);
  EXPECT_EQ(robust_number(json, "", "flights_per_evaluation"), 3.0);
  // robust.csv: the nominal row, then one row per held-out mismatch; summary.json's worst is the
  // largest of a column and its 0.5-quantile the 2nd smallest of 3.
  const auto rows = lines(file("o/robust.csv"));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0], "mismatch,start,nominal_best,robust_best");
  const char* points[] = {"start", "nominal_best", "robust_best"};
  for (std::size_t c = 0; c < 3; ++c) {
    std::vector<double> col;
    for (std::size_t i = 2; i < rows.size(); ++i) col.push_back(robust_cell(fields(rows[i])[c + 1]));
    std::sort(col.begin(), col.end());
    EXPECT_EQ(robust_number(json, points[c], "worst"), col[2]) << points[c];
    EXPECT_EQ(robust_number(json, points[c], "quantile"), col[1]) << points[c];
    EXPECT_GE(robust_number(json, points[c], "worst"), robust_number(json, points[c], "quantile"));
    EXPECT_EQ(robust_number(json, points[c], "nominal"), robust_cell(fields(rows[1])[c + 1])) << points[c];
    EXPECT_EQ(robust_number(json, points[c], "flights"), 6.0);
  }
  // The robust optimum without a mismatch is the plain validation of the best point.
  const std::size_t v = json.find("\"validation\":");
  ASSERT_NE(v, std::string::npos);
  EXPECT_EQ(robust_number(json, "robust_best", "nominal"), json_number(json.substr(v), "best_objective"));
  // The cost of robustness, as summary.json and the line printed on stdout say it.
  // On this run (the vertical gain C_eta, which a mass mismatch acts on) the two optima differ.
  const double a = robust_number(json, "nominal_best", "nominal"), b = robust_number(json, "robust_best", "nominal");
  ASSERT_NE(a, b);
  EXPECT_NEAR(robust_number(json, "", "cost_of_robustness_percent"), 100.0 * (b - a) / std::fabs(a), 1e-9);
  const double qa = robust_number(json, "nominal_best", "quantile"), qb = robust_number(json, "robust_best", "quantile");
  EXPECT_NEAR(robust_number(json, "", "quantile_bought_percent"), 100.0 * (qa - qb) / std::fabs(qa), 1e-9);
  EXPECT_NE(r.out.find("optimize: robustness costs "), std::string::npos) << r.out;
  EXPECT_NE(md.find("**robustness costs "), std::string::npos) << md;
  // mismatches.csv: 3 search and 3 held-out mismatches, each a value per dimension.
  const auto m = lines(file("o/mismatches.csv"));
  ASSERT_EQ(m.size(), 7u);
  EXPECT_EQ(m[0], "set,k,seed,vehicle.mass,vehicle.Jx,vehicle.Jy,vehicle.Jz,vehicle.motor_tau");
  for (std::size_t i = 1; i < m.size(); ++i) {
    const auto f = fields(m[i]);
    ASSERT_EQ(f.size(), 8u);
    EXPECT_LE(std::fabs(robust_cell(f[3])), 0.10);
    EXPECT_LE(std::fabs(robust_cell(f[4])), 0.20);
    EXPECT_GE(robust_cell(f[7]), 0.025);
    EXPECT_LE(robust_cell(f[7]), 0.1);
  }
  EXPECT_NE(file("o/best_flights.csv").find("above@m2,"), std::string::npos);
}

TEST_F(optimize_robust_cli, WritesTheSameFilesForAnyNumberOfThreads) {
  ASSERT_EQ(run(kSmallRobustRun + "--validate 2 --robust 3 --quiet --out a").code, 0);
  const std::string one = std::string(kSmallRobustRun).replace(kSmallRobustRun.find("--jobs 2"), 8, "--jobs 1");
  ASSERT_EQ(run(one + "--validate 2 --robust 3 --quiet --out b").code, 0);
  for (const char* f : {"history.csv", "best_flights.csv", "mismatches.csv", "robust.csv", "validation.csv"})
    EXPECT_EQ(file(std::string("a/") + f), file(std::string("b/") + f)) << f;
}

TEST_F(optimize_robust_cli, WithoutRobustNothingChanges) {
  const auto plain = run(kSmallRobustRun + "--validate 2 --quiet --out p");
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_EQ(file("p/optimize.md").find("Robustness"), std::string::npos);
  EXPECT_EQ(file("p/summary.json").find("\"robust\""), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path("p/robust.csv")));
}

TEST_F(optimize_robust_cli, RefusesBadRobustOptionsNamingThemAndWritesNothing) {
  const struct { const char* args; const char* error; } cases[] = {
      {"--robust 0", "--robust: needs at least 1 mismatch, got 0"},
      {"--robust 3 --robust-quantile 0", "--robust-quantile: must be in (0, 1]"},
      {"--robust 3 --robust-quantile 1.5", "--robust-quantile: must be in (0, 1]"},
      {"--robust 3 --mass-mismatch -0.1", "--mass-mismatch: must be in [0, 1)"},
      {"--robust 3 --inertia-mismatch 1", "--inertia-mismatch: must be in [0, 1)"},
      {"--robust 3 --motor-tau-range 0.1:0.05", "--motor-tau-range: need 0 <= LO <= HI (s), got '0.1:0.05'"},
      {"--robust 3 --motor-tau-range -0.1:0.05", "--motor-tau-range: need 0 <= LO <= HI"},
      {"--robust 3 --motor-tau-range 0.05", "--motor-tau-range: expected LO:HI"},
      {"--robust-quantile 0.9", "--robust-quantile: only with --robust K"},
      {"--robust 3 --pareto 2", "--pareto: not available with --robust"},
      {"--robust 3 --validate 0", "--validate: --robust compares the gains on held-out flights"},
  };
  for (const auto& c : cases) {
    const auto r = run(kSmallRobustRun + c.args + " --out o");
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.err.find(c.error), std::string::npos) << c.args << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(path("o")));
}

}  // namespace
}  // namespace varp
