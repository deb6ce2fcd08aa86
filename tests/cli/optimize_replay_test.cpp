// `varp optimize`'s best_config.ini is the complete configuration of the search (law, plant,
// vehicle, constraints, gains), so that `varp simulate --config best_config.ini --scenario X` flies
// the search's flight X to the bit, under a non-default band too; the scenario parameters
// (derived from the catalog) are left to --scenario unless the search flew with them on every
// scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "json_number.hpp"
#include "read_file.hpp"
#include "run_varp.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/replay_ini.hpp"

namespace varp {
namespace {

using testing_support::json_number;
using testing_support::read_file;
using testing_support::VarpCommandTest;

/// A CSV file as rows of column name -> text.
std::vector<std::map<std::string, std::string>> replay_rows(const std::string& text) {
  const auto ls = testing_support::lines(text);
  std::vector<std::map<std::string, std::string>> rows;
  if (ls.empty()) return rows;
  const auto header = testing_support::fields(ls[0]);
  for (std::size_t i = 1; i < ls.size(); ++i) {
    const auto f = testing_support::fields(ls[i]);
    std::map<std::string, std::string> r;
    for (std::size_t k = 0; k < header.size() && k < f.size(); ++k) r[header[k]] = f[k];
    rows.push_back(r);
  }
  return rows;
}

double replay_number(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

bool lists(const std::vector<std::string>& v, const std::string& name) {
  return std::find(v.begin(), v.end(), name) != v.end();
}

// ---------------------------------------------------------------- the scenario parameters

TEST(replay_ini, ScenarioParametersAreThoseTheCatalogSets) {
  const auto& keys = scenario_parameters();
  // The catalog's entries set the target, the targets' list and mode, the impulses, the random
  // initial conditions with their seeds, the flight time and gain set 2's steering gain.
  for (const char* k : {"target.q", "target.list", "target.mode", "disturbance.impulses", "init.random", "sim.seed",
                        "sim.tf", "gains.C2"})
    EXPECT_TRUE(lists(keys, k)) << k;
  // No entry changes the vehicle, the law or the other gains.
  for (const char* k : {"vehicle.w_max", "vehicle.mass", "controller.law", "controller.plant", "gains.C1"})
    EXPECT_FALSE(lists(keys, k)) << k;
}

TEST(replay_ini, AScenarioParameterSetByTheOverridesIsKeptEvenAtItsDefaultValue) {
  const Config standard;
  const std::string c2 = get_param(standard, "gains.C2");
  const auto set = scenario_parameters_set_by([&](Config& c) {
    set_param(c, "gains.C2", c2);  // the default: only a probe of every scenario tells it was set
    set_param(c, "vehicle.w_max", "420");
  });
  EXPECT_EQ(set, std::vector<std::string>{"gains.C2"});
  EXPECT_TRUE(scenario_parameters_set_by([](Config&) {}).empty());
}

TEST(replay_ini, AReplayFileLeavesTheScenarioToTheScenarioAndSetsEverythingElse) {
  Config c;
  set_param(c, "vehicle.w_max", "420");
  set_param(c, "gains.C2", "0.07");
  const std::string text = replay_ini(c, {"gains.C2"}, "# a replay\n");
  EXPECT_EQ(text.rfind("# a replay\n", 0), 0u);
  for (const char* name : {"above", "above-random"}) {
    const Config scenario = scenario_config(name);
    Config replay = scenario;
    load_ini_text(replay, text, "replay.ini");
    for (const auto& p : param_table()) {
      const bool left = lists(scenario_parameters(), p.name) && p.name != "gains.C2";
      EXPECT_EQ(p.get(replay), p.get(left ? scenario : c)) << name << " " << p.name;
    }
  }
}

// ---------------------------------------------------------------- best_config.ini

class optimize_replay : public VarpCommandTest {};

/// `simulate` with best_config.ini flies each flight of best_flights.csv (the catalog scenarios and
/// the random flight) to the bit; the band violation is that of the band [w_min, 420]. The search
/// also shortens every flight (sim.tf, a parameter the scenarios set): the file keeps that.
TEST_F(optimize_replay, BestConfigReplaysEveryFlightOfTheSearchUnderANonDefaultBand) {
  const auto o = run("optimize --scenarios above,horizontal --random 1 --vehicle.w_max=420 --sim.tf=60 "
                     "--budget 6 --validate 0 --quiet --jobs 1 --out o");
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string ini = file("o/best_config.ini");
  EXPECT_NE(ini.find("\nw_max = 420\n"), std::string::npos);
  EXPECT_NE(ini.find("\ntf = 60\n"), std::string::npos);
  const auto flights = replay_rows(file("o/best_flights.csv"));
  ASSERT_EQ(flights.size(), 3u);
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const auto& f = flights[i];
    const bool random = f.at("flight").find("/rand") != std::string::npos;
    const std::string sim = "sim" + std::to_string(i);
    const std::string extra = random ? " --init.random=true --sim.seed=" + f.at("seed") : "";
    const auto r =
        run("simulate --config o/best_config.ini --scenario " + f.at("scenario") + extra + " --quiet --out " + sim);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string s = file(sim + "/summary.json");
    const std::string& name = f.at("flight");
    EXPECT_EQ(json_number(s, "integrated_effort"), replay_number(f.at("effort"))) << name;
    EXPECT_EQ(json_number(s, "band_violation"), replay_number(f.at("band_violation"))) << name;
    EXPECT_EQ(json_number(s, "min_w2"), replay_number(f.at("min_w2"))) << name;
    EXPECT_EQ(json_number(s, "min_r33"), replay_number(f.at("min_r33"))) << name;
    EXPECT_EQ(json_number(s, "max_tilt_deg"), replay_number(f.at("max_tilt_deg"))) << name;
    if (f.at("met_target") == "1") {
      EXPECT_EQ(json_number(s, "time_to_target"), replay_number(f.at("time_to_target"))) << name;
    }
    // The band is [w_min, 420]: the violation is the worse of its two signed margins.
    const double w_min = Config{}.vehicle.w_min;
    const double margin =
        std::max(w_min - json_number(s, "min_rotor_speed"), json_number(s, "max_rotor_speed") - 420.0);
    EXPECT_NEAR(json_number(s, "band_violation"), margin, 1e-9) << name;
  }
}

/// With random spheres from the flags and obstacles.Cr searched, the search flies the fields of its
/// start point (the keep-out derived at Cr = 0.1); best_config.ini records that keep-out, so a
/// replay at the best Cr meets the same spheres: the same clearance to the bit.
TEST_F(optimize_replay, BestConfigReplaysTheRandomFieldsTheSearchFlew) {
  const auto o = run("optimize --scenarios none --random 2 --random-scenario horizontal --obstacles.random_count=2 "
                     "--obstacles.Cr=0.1 --obstacles.lr=0.2 --params obstacles.Cr=0.02:1 --sim.tf=20 --budget 6 "
                     "--validate 0 --quiet --jobs 1 --out o");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_NE(file("o/best_config.ini").find("\nrandom_keep_out = "), std::string::npos);
  const auto flights = replay_rows(file("o/best_flights.csv"));
  ASSERT_EQ(flights.size(), 2u);
  for (std::size_t i = 0; i < flights.size(); ++i) {
    const auto& f = flights[i];
    const std::string sim = "sim" + std::to_string(i);
    const auto r = run("simulate --config o/best_config.ini --scenario horizontal --init.random=true --sim.seed=" +
                       f.at("seed") + " --quiet --out " + sim);
    ASSERT_LE(r.code, 3) << r.err;  // a collision is a finding of the search too
    const std::string s = file(sim + "/summary.json");
    EXPECT_EQ(json_number(s, "m"), replay_number(f.at("min_clearance"))) << f.at("flight");
  }
}

/// The optimised gains committed in results/ (one run per plant and per law) replay: simulate with
/// a run's best_config.ini flies its horizontal flight as best_flights.csv records it, and its
/// best.ini alone carries the law the gains belong to.
TEST_F(optimize_replay, EveryCommittedOptimumReplaysWithItsLawFromResults) {
  for (const char* run_dir : {"optimize-ideal", "optimize-rotors", "optimize-rotors-damped", "optimize-rotors-se3"}) {
    SCOPED_TRACE(run_dir);
    const std::string dir = std::string(VARP_SOURCE_DIR) + "/results/" + run_dir;
    const auto flights = replay_rows(read_file(dir + "/best_flights.csv"));
    const auto h = std::find_if(flights.begin(), flights.end(), [](const auto& f) { return f.at("flight") == "horizontal"; });
    ASSERT_NE(h, flights.end());
    const std::string out = std::string("replay-") + run_dir;
    const auto r = run("simulate --config " + dir + "/best_config.ini --scenario horizontal --quiet --out " + out);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string s = file(out + "/summary.json");
    EXPECT_EQ(json_number(s, "integrated_effort"), replay_number(h->at("effort")));
    EXPECT_EQ(json_number(s, "time_to_target"), replay_number(h->at("time_to_target")));
    // best.ini: the gains with their law (the run's config.ini names it).
    const std::string ini = read_file(dir + "/config.ini");
    const std::size_t at = ini.find("\nlaw = ") + 1;
    const std::string law_line = ini.substr(at, ini.find('\n', at) - at);
    const auto g = run("simulate --config " + dir + "/best.ini --scenario horizontal --quiet --out gains-" + out);
    ASSERT_EQ(g.code, 0) << g.err;
    EXPECT_NE(file("gains-" + out + "/config.ini").find("\n" + law_line + "\n"), std::string::npos) << law_line;
  }
}

}  // namespace
}  // namespace varp
