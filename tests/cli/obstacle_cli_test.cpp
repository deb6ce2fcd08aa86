// Random obstacle fields through the command: a Monte Carlo with random spheres gives the same
// bytes for any --jobs, and compare on a sphere across the path shows every law's outcome and
// clearance (docs/obstacles.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "run_varp.hpp"

namespace varp {
namespace obstacle_cli_test {

using testing_support::fields;
using testing_support::lines;
using testing_support::VarpCommandTest;

class obstacle_command : public VarpCommandTest {};

TEST_F(obstacle_command, MonteCarloWithRandomSpheresGivesTheSameBytesForOneAndTwoJobs) {
  const std::string args =
      "montecarlo --scenario horizontal --controller.law geometric-se3 --sim.tf 12 --samples 6 --seed 3 "
      "--obstacles.random_count 2 --obstacles.random_spread 0.6 --obstacles.random_radius_max 0.4 --quiet";
  const auto one = run(args + " --jobs 1 --out mc1");
  ASSERT_EQ(one.code, 0) << one.err;
  const auto two = run(args + " --jobs 2 --out mc2");
  ASSERT_EQ(two.code, 0) << two.err;
  for (const char* f : {"samples.csv", "summary.json", "failures.csv"})
    EXPECT_EQ(file(std::string("mc1/") + f), file(std::string("mc2/") + f)) << f;
  const auto rows = lines(file("mc1/samples.csv"));
  ASSERT_EQ(rows.size(), 7u);
  const auto header = fields(rows[0]);
  const auto col = std::find(header.begin(), header.end(), "min_clearance") - header.begin();
  ASSERT_LT(static_cast<std::size_t>(col), header.size());
  // Different flights meet different fields: the clearances are not all equal.
  std::vector<std::string> clearances;
  for (std::size_t i = 1; i < rows.size(); ++i) clearances.push_back(fields(rows[i])[static_cast<std::size_t>(col)]);
  EXPECT_FALSE(clearances[0].empty());
  EXPECT_NE(std::count(clearances.begin(), clearances.end(), clearances[0]), 6);
  const std::string summary = file("mc1/summary.json");
  for (const char* key : {"\"rates\"", "\"collision\"", "\"trapped\"", "\"min_clearance\""})
    EXPECT_NE(summary.find(key), std::string::npos) << key;
}

TEST_F(obstacle_command, CompareOnASphereAcrossThePathShowsGeometricSe3Colliding) {
  const auto r = run(
      "compare --laws double-varp,double-varp-damped,so3-varp-full,geometric-se3 --scenarios horizontal "
      "--plant ideal --sim.tf 20 --obstacles.spheres '2,0.3,0,0.5' --quiet --out cmp");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto csv = lines(file("cmp/compare.csv"));
  ASSERT_EQ(csv.size(), 5u);
  const auto header = fields(csv[0]);
  const auto at = [&](const std::vector<std::string>& f, const std::string& name) {
    return f[static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin())];
  };
  for (std::size_t k = 1; k < csv.size(); ++k) {
    const auto f = fields(csv[k]);
    ASSERT_GE(f.size(), header.size()) << csv[k];  // the reason, last, may hold commas
    ASSERT_FALSE(at(f, "min_clearance").empty()) << csv[k];
    const double clearance = std::stod(at(f, "min_clearance"));
    if (at(f, "law") == "geometric-se3") {
      EXPECT_EQ(at(f, "status"), "collision") << csv[k];
      EXPECT_LT(clearance, 0.0);
    } else {
      EXPECT_NE(at(f, "status"), "collision") << csv[k];
      EXPECT_GT(clearance, 0.0) << csv[k];
    }
  }
  const std::string md = file("cmp/compare.md");
  EXPECT_NE(md.find("worst clearance (m)"), std::string::npos) << md;
  EXPECT_NE(md.find("## Outcome and smallest clearance (m) per flight"), std::string::npos) << md;
  EXPECT_NE(md.find("collision ("), std::string::npos) << md;
}

}  // namespace obstacle_cli_test
}  // namespace varp
