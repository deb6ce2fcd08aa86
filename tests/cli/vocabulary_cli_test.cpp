// The shared vocabulary as a user meets it (docs/metrics.md): each study names the success rule it
// counted, and its count is that rule applied to its own rows; the rotor band's help gives rpm.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <utility>
#include <string>
#include <vector>

#include "run_varp.hpp"

namespace varp {
namespace vocabulary_cli_test {

using testing_support::fields;
using testing_support::lines;
using testing_support::VarpCommandTest;

class vocabulary_command : public VarpCommandTest {};

/// The column index of `name` in a CSV header (-1 if absent).
int column(const std::string& header, const std::string& name) {
  const auto f = fields(header);
  for (std::size_t i = 0; i < f.size(); ++i)
    if (f[i] == name) return static_cast<int>(i);
  return -1;
}

// Monte Carlo's summary.json names its rule, and its successes are the rows that meet it:
// status ok, settled (a time to target) and realizable. A narrow band (w_max = 330 rad/s, hover
// 319.2) makes some flights settle with unrealizable speeds: the case the two rules disagree on.
TEST_F(vocabulary_command, MonteCarloNamesItsSuccessRuleAndCountsByIt) {
  const auto r =
      run("montecarlo --scenario horizontal-random --samples 6 --vehicle.w_max 330 --quiet --out mc");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string json = file("mc/summary.json");
  EXPECT_NE(json.find("\"success_rule\": \"met_target_within_limits\""), std::string::npos) << json;
  const auto rows = lines(file("mc/samples.csv"));
  ASSERT_EQ(rows.size(), 7u);
  const int status = column(rows[0], "status"), ttt = column(rows[0], "time_to_target"),
            real = column(rows[0], "realizable"), success = column(rows[0], "success");
  ASSERT_TRUE(status >= 0 && ttt >= 0 && real >= 0 && success >= 0) << rows[0];
  int successes = 0, settled_unrealizable = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto f = fields(rows[k]);
    const bool settled = f[status] == "ok" && !f[ttt].empty(), rule = settled && f[real] == "1";
    EXPECT_EQ(f[success], rule ? "1" : "0") << rows[k];
    successes += rule;
    settled_unrealizable += settled && !rule;
  }
  EXPECT_GT(settled_unrealizable, 0) << "no flight tells the two rules apart";
  EXPECT_GT(successes, 0);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(json, m, std::regex("\"successes\": ([0-9]+)"))) << json;
  EXPECT_EQ(std::stoi(m[1].str()), successes);
}

/// The number at "key": { ... "stat": x } in a JSON text, where key opens an object (NaN if absent).
double stat_of(const std::string& json, const std::string& key, const std::string& stat) {
  const std::size_t at = json.find("\"" + key + "\": {");
  if (at == std::string::npos) return std::nan("");
  std::smatch m;
  const std::string rest = json.substr(at, json.find('}', at) - at);
  if (!std::regex_search(rest, m, std::regex("\"" + stat + "\": (-?[0-9.eE+-]+)"))) return std::nan("");
  return std::stod(m[1].str());
}

// Monte Carlo's rotor-speed distributions come in rpm too: each statistic is the rad/s one times
// 60 / (2 pi).
TEST_F(vocabulary_command, MonteCarloGivesTheRotorSpeedDistributionsInRpmToo) {
  const auto r = run("montecarlo --scenario horizontal-random --samples 5 --quiet --out mc");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string json = file("mc/summary.json");
  for (const auto& [rad, rpm] :
       {std::pair{"min_rotor_speed", "min_rpm"}, std::pair{"max_rotor_speed", "max_rpm"}})
    for (const char* stat : {"min", "q05", "median", "q95", "max", "mean"}) {
      const double w = stat_of(json, rad, stat), n = stat_of(json, rpm, stat);
      ASSERT_TRUE(std::isfinite(w) && std::isfinite(n)) << rad << " " << stat << " in " << json;
      EXPECT_NEAR(n, w * 60.0 / (2.0 * 3.141592653589793), 1e-9 * n) << rpm << " " << stat;
    }
}

// compare.md names the rule of its plant: met_target where the rotors act, with the realizable
// band required on the ideal plant.
TEST_F(vocabulary_command, CompareNamesTheSuccessRuleOfItsPlant) {
  for (const std::string plant : {"rotors", "ideal"}) {
    const auto r = run("compare --laws double-varp --scenarios vertical --quiet --plant " + plant +
                       " --out cmp-" + plant);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string md = file("cmp-" + plant + "/compare.md");
    const std::string rule = plant == "rotors" ? "met_target" : "met_target_within_limits";
    EXPECT_NE(md.find("Success (`" + rule + "`"), std::string::npos) << md;
  }
}

// summary.json gives the rotor speeds in both units and the second effort measure; the rotor band's
// help says the unit and the rpm factor.
TEST_F(vocabulary_command, SimulateWritesRpmTwinsAndTheRotorDeviationAndTheHelpSaysTheUnit) {
  const auto r = run("simulate --scenario vertical --out v");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string json = file("v/summary.json");
  for (const char* key :
       {"\"min_rpm\"", "\"max_rpm\"", "\"band_violation_rpm\"", "\"integrated_rotor_deviation\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  const auto help = run("simulate --help");
  ASSERT_EQ(help.code, 0) << help.err;
  for (const char* p : {"vehicle.w_min", "vehicle.w_max"}) {
    const std::size_t at = help.out.find(std::string("--") + p);
    ASSERT_NE(at, std::string::npos) << p;
    // The option's text up to the next option, its wrapped lines joined by single spaces.
    const std::string text = help.out.substr(at, help.out.find("\n  --", at) - at);
    const std::string line = std::regex_replace(text, std::regex("\\s+"), " ");
    EXPECT_NE(line.find("(rad/s; rpm = 9.549 x rad/s)"), std::string::npos) << line;
  }
}

}  // namespace vocabulary_cli_test
}  // namespace varp
