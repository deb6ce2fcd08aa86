// `varp optimize` reports the objective's sensitivities at the best point in optimize.md and
// summary.json (--sensitivities auto|on|off, --sensitivity-step), without touching history.csv,
// and refuses bad values of the two options naming them.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "json_number.hpp"
#include "run_varp.hpp"

namespace varp {
namespace {

using testing_support::json_number;

class optimize_sensitivity_cli : public testing_support::VarpCommandTest {};

/// C1 and kv, which the default law (double-varp) never reads: 9 evaluations, 2 n^2 + 1 for n = 2.
const std::string kTwoGains =
    "optimize --scenarios horizontal --sim.tf=6 --params gains.C1,gains.kv --algorithm LN_COBYLA --validate 0 "
    "--jobs 2 --quiet ";

/// The number of `key` inside summary.json's "sensitivities" object.
double sensitivity_number(const std::string& json, const std::string& key) {
  const std::size_t s = json.find("\"sensitivities\":");
  return s == std::string::npos ? std::nan("") : json_number(json.substr(s), key);
}

TEST_F(optimize_sensitivity_cli, ReportsTheIgnoredGainAsTheFlattestDirectionAndLeavesTheHistoryAlone) {
  const auto on = run(kTwoGains + "--budget 9 --out on");
  ASSERT_EQ(on.code, 0) << on.err;
  const std::string md = file("on/optimize.md"), json = file("on/summary.json");
  ASSERT_NE(md.find("## Sensitivities at the best point"), std::string::npos) << md;
  EXPECT_NE(md.find("The flattest direction is +1 gains.kv (eigenvalue 0)"), std::string::npos) << md;
  EXPECT_NE(md.find("| gains.kv | ln p | 4 | 0 | 0 | 0 | 0 |"), std::string::npos) << md;
  EXPECT_NE(json.find("\"computed\": true"), std::string::npos) << json;
  EXPECT_EQ(sensitivity_number(json, "evaluations"), 9.0);
  EXPECT_EQ(sensitivity_number(json, "step"), 0.03);
  // The centre probe is the best point of the search: the same number to the last digit.
  EXPECT_EQ(sensitivity_number(json, "objective"), json_number(json, "best_objective"));
  const std::size_t g = json.find("\"gradient\":");
  ASSERT_NE(g, std::string::npos);
  EXPECT_EQ(json_number(json.substr(g), "gains.kv"), 0.0);
  EXPECT_NE(json_number(json.substr(g), "gains.C1"), 0.0);

  const auto off = run(kTwoGains + "--budget 9 --sensitivities off --out off");
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_EQ(file("off/history.csv"), file("on/history.csv"));
  EXPECT_NE(file("off/summary.json").find("\"computed\": false"), std::string::npos);
}

TEST_F(optimize_sensitivity_cli, SaysWhetherTheObjectiveStillFallsBeyondABoundTheBestPointSitsOn) {
  // C1 starts at 4, the upper bound of [1, 4]; one evaluation: the best point is the start. The
  // probe above the bound is flown, and its slope decides the sentence.
  const auto r = run("optimize --scenarios horizontal --sim.tf=6 --params gains.C1=1:4 --budget 1 --validate 0 "
                     "--sensitivities on --quiet --out o");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string md = file("o/optimize.md"), json = file("o/summary.json");
  EXPECT_EQ(sensitivity_number(json, "probes_outside_box"), 1.0);
  const std::size_t f = json.find("\"forward_slope\":");
  ASSERT_NE(f, std::string::npos);
  const double forward = json_number(json.substr(f), "gains.C1");
  ASSERT_TRUE(std::isfinite(forward)) << json;
  const std::string sentence = std::string("gains.C1 is at its upper bound, and the objective ") +
                               (forward < 0.0 ? "still falls" : "does not fall") + " beyond it (forward slope ";
  EXPECT_NE(md.find(sentence), std::string::npos) << md;
}

TEST_F(optimize_sensitivity_cli, AutoSaysWhyTheyAreMissingWhenTheyCostMoreThanTheBudget) {
  const auto r = run(kTwoGains + "--budget 8 --out o");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(file("o/optimize.md").find("Not computed: they cost 9 evaluations (2 n^2 + 1, n = 2), more than "
                                       "--budget 8 (--sensitivities on computes them)."),
            std::string::npos)
      << file("o/optimize.md");
  EXPECT_NE(file("o/summary.json").find("\"computed\": false"), std::string::npos);
}

TEST_F(optimize_sensitivity_cli, RefusesABadModeOrStepNamingTheOptionAndWritesNothing) {
  const auto mode = run(kTwoGains + "--budget 9 --sensitivities maybe --out o");
  EXPECT_NE(mode.code, 0);
  EXPECT_NE(mode.err.find("--sensitivities: expected auto, on or off, got 'maybe'"), std::string::npos) << mode.err;
  for (const char* step : {"0", "-0.01", "2"}) {
    const auto r = run(kTwoGains + "--budget 9 --sensitivity-step=" + step + " --out o");
    EXPECT_NE(r.code, 0) << step;
    EXPECT_NE(r.err.find("--sensitivity-step: must be in (0, 1]"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(path("o")));
}

}  // namespace
}  // namespace varp
