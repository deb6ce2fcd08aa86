// `varp compare`: control laws side by side over catalog scenarios (and random-initial-condition
// flights) on one plant. The table's rows are the flights run_flight flies; the output does not
// depend on --jobs; bad options are refused before anything is flown.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "run_varp.hpp"
#include "varp/model/random.hpp"

namespace varp {
namespace {

using testing_support::VarpCommandTest;

using testing_support::lines;

using testing_support::fields;

class compare_command : public VarpCommandTest {};

const char* kArgs =
    "compare --laws double-varp,geometric-se3 --scenarios horizontal,vertical --montecarlo 2 "
    "--seed 7 --quiet";

TEST_F(compare_command, WritesOneRowPerLawAndFlightMatchingDirectFlights) {
  const auto r = run(std::string(kArgs) + " --jobs 2 --out cmp");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"compare.csv", "compare.md", "config.ini", "manifest.json"})
    EXPECT_TRUE(std::filesystem::is_regular_file(path("cmp") / f)) << f;
  const auto csv = lines(file("cmp/compare.csv"));
  ASSERT_EQ(csv.size(), 1u + 2u * 4u);  // header, 2 laws x (2 scenarios + 2 random flights)
  const auto header = fields(csv[0]);
  EXPECT_EQ(header.front(), "law");
  EXPECT_EQ(header.back(), "reason");
  const auto at = [&](const std::vector<std::string>& f, const std::string& name) {
    return f[static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin())];
  };
  // Row order: law-major, then the scenarios, then the random flights.
  const std::vector<std::string> flights{"horizontal", "vertical", "horizontal/mc0", "horizontal/mc1"};
  for (std::size_t k = 0; k < 8; ++k) {
    const auto f = fields(csv[k + 1]);
    ASSERT_EQ(f.size(), header.size()) << csv[k + 1];
    EXPECT_EQ(at(f, "law"), k < 4 ? "double-varp" : "geometric-se3");
    EXPECT_EQ(at(f, "flight"), flights[k % 4]);
    // Each row is the flight run_flight flies: the catalog scenario on the rotors plant (the
    // default), the random ones with the derived seeds.
    Config c;
    apply_scenario(c, "horizontal");
    if (k % 4 == 1) {
      c = Config{};
      apply_scenario(c, "vertical");
    }
    if (k % 4 >= 2) {
      c.init.random = true;
      c.sim.seed = derive_seed(7, k % 4 - 2);
    }
    c.controller.plant = "rotors";
    c.controller.law = at(f, "law");
    EXPECT_EQ(at(f, "seed"), std::to_string(c.sim.seed));
    const Summary s = run_flight(c);
    EXPECT_EQ(at(f, "status"), to_string(s.status));
    EXPECT_EQ(at(f, "time_to_target"), s.time_to_target ? format_number(*s.time_to_target) : "");
    EXPECT_EQ(at(f, "final_distance"), format_number(s.final_distance));
    EXPECT_EQ(at(f, "saturation_time"), format_number(s.max_saturation_time()));
    EXPECT_EQ(at(f, "max_torque_error"), format_number(s.max_torque_error));
    EXPECT_EQ(at(f, "success"), s.met_target() ? "1" : "0");
  }
  const std::string md = file("cmp/compare.md");
  EXPECT_NE(md.find("| law | success | time to target (s) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| double-varp | "), std::string::npos) << md;
  EXPECT_NE(md.find("| geometric-se3 | "), std::string::npos) << md;
  EXPECT_NE(md.find("| horizontal/mc1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Plant: rotors (band [100, 500] rad/s, motor_tau 0.05 s"), std::string::npos) << md;
  EXPECT_NE(file("cmp/manifest.json").find("\"command\": \"compare\""), std::string::npos);
  EXPECT_NE(file("cmp/config.ini").find("plant = rotors"), std::string::npos);
}

TEST_F(compare_command, ResultsDoNotDependOnTheNumberOfThreads) {
  ASSERT_EQ(run(std::string(kArgs) + " --jobs 1 --out a").code, 0);
  ASSERT_EQ(run(std::string(kArgs) + " --jobs 3 --out b").code, 0);
  EXPECT_EQ(file("a/compare.csv"), file("b/compare.csv"));
  EXPECT_EQ(file("a/compare.md"), file("b/compare.md"));
}

TEST_F(compare_command, DefaultsCompareTheFourLawsOnTheRotorsPlant) {
  const auto r = run("compare --scenarios vertical --sim.tf=5 --quiet --out d");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto csv = lines(file("d/compare.csv"));
  ASSERT_EQ(csv.size(), 5u);
  std::vector<std::string> laws;
  for (std::size_t k = 1; k < csv.size(); ++k) laws.push_back(fields(csv[k]).front());
  EXPECT_EQ(laws, law_names());
  EXPECT_NE(file("d/compare.md").find("Plant: rotors"), std::string::npos);
}

TEST_F(compare_command, SummaryLineNamesTheDirectoryWrittenWithoutATrailingSlash) {
  const auto r = run("compare --laws double-varp --scenarios vertical --sim.tf=2 --out cmp/");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out,
            "compare: 1 law x 1 flight on the rotors plant, 0 successes; 1 flown, 0 resumed; wrote cmp\n");
}

TEST_F(compare_command, AKilledRunResumesToTheFilesOfAnUninterruptedOne) {
  const std::string study =
      "compare --laws double-varp --scenarios none --montecarlo 100 --sim.tf=8 --jobs 1";
  ASSERT_EQ(run(study + " --quiet --out full").code, 0);
  ASSERT_TRUE(kill_midway(study + " --out cmp", dir_ / "cmp.partial" / "flights-r0.log", 10))
      << "the run finished before it could be interrupted";
  const auto r = run(study + " --out cmp");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find(" 0 resumed"), std::string::npos) << r.out;
  EXPECT_EQ(file("cmp/compare.csv"), file("full/compare.csv"));
  EXPECT_EQ(file("cmp/compare.md"), file("full/compare.md"));
  EXPECT_FALSE(std::filesystem::exists(path("cmp.partial")));
}

TEST_F(compare_command, RefusesBadOptionsBeforeFlying) {
  auto r = run("compare --laws double-varp,pid --out x");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--laws: unknown control law 'pid' (valid: double-varp, double-varp-damped, "
                       "so3-varp-full, geometric-se3)"),
            std::string::npos)
      << r.err;
  r = run("compare --scenarios above,nowhere --out x");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--scenarios: unknown scenario 'nowhere'"), std::string::npos) << r.err;
  r = run("compare --plant wind --out x");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--plant: unknown plant 'wind' (valid: ideal, rotors)"), std::string::npos) << r.err;
  r = run("compare --scenarios horizontal --gains.kappa=-1 --out x");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--gains.kappa: must be non-negative"), std::string::npos) << r.err;
  r = run("compare --scenarios horizontal --out");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(std::filesystem::exists(path("x")));
}

}  // namespace
}  // namespace varp
