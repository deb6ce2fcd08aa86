// `varp sweep` driven as a user would (the built binary VARP_EXE): each method generates the
// documented points, the recorded responses are those of a direct run_flight of the same
// configuration, and every kind of bad input is refused (exit 2, a message naming the problem, no
// output directory).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "csv.hpp"
#include "run_varp.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;

using Result = testing_support::CommandResult;
using testing_support::count_lines;
using testing_support::read_file;

using testing_support::Csv;
using testing_support::read_csv;

// A 4 m flight, short: enough for every response to be non-trivial, fast to run.
constexpr const char* kBase = "--scenario horizontal --sim.tf=6";

class sweep : public testing_support::VarpCommandTest {
 protected:
  /// `varp sweep ARGS kBase --out NAME`, expected to succeed; its sweep.csv.
  Csv sweep_csv(const std::string& args, const std::string& name = "out") const {
    const Result r = run("sweep " + args + " " + kBase + " --quiet --out " + name);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.out.empty()) << "--quiet: " << r.out;
    return read_csv(dir_ / name / "sweep.csv");
  }
};

TEST_F(sweep, GridHasNPlusOnePointsPerAxisInAFullTensorWithTheFirstParameterFastest) {
  {
    const Csv c = sweep_csv("--method grid --bounds 'gains.C1=2:6,gains.C2=0.01:0.04' --partitions 3 "
                            "--responses final_distance");
    ASSERT_EQ(c.rows.size(), 16u);
    EXPECT_EQ(c.header, (std::vector<std::string>{"index", "gains.C1", "gains.C2", "status", "final_distance"}));
    std::set<std::pair<std::string, std::string>> combos;
    for (std::size_t k = 0; k < c.rows.size(); ++k) {
      EXPECT_EQ(c.rows[k][0], std::to_string(k));
      combos.emplace(c.rows[k][1], c.rows[k][2]);
      // First parameter fastest: C1 index k % 4, C2 index k / 4.
      EXPECT_DOUBLE_EQ(c.num(k, "gains.C1"), 2.0 + 4.0 * static_cast<double>(k % 4) / 3.0) << k;
      EXPECT_DOUBLE_EQ(c.num(k, "gains.C2"), 0.01 + 0.03 * static_cast<double>(k / 4) / 3.0) << k;
    }
    EXPECT_EQ(combos.size(), 16u);
    // The end points exactly.
    EXPECT_EQ(c.rows[0][1], "2");
    EXPECT_EQ(c.rows[0][2], "0.01");
    EXPECT_EQ(c.rows[15][1], "6");
    EXPECT_EQ(c.rows[15][2], "0.04");
  }
  {
    const Csv c = sweep_csv("--method grid --bounds 'C1=2:6,C2=0.01:0.04,mu=0.5:1' "
                            "--partitions 'C1=1,C2=2,mu=1' --responses ok",
                            "three");
    EXPECT_EQ(c.rows.size(), 2u * 3u * 2u);
    std::set<std::vector<std::string>> distinct;
    for (const auto& r : c.rows) distinct.insert({r[1], r[2], r[3]});
    EXPECT_EQ(distinct.size(), 12u);
  }
}

TEST_F(sweep, VectorHasStepsPlusOnePointsWithExactEndPoints) {
  const Csv c = sweep_csv("--method vector --from 'C1=2,C2=0.01' --to 'C2=0.03,C1=4.1' --steps 7 --responses ok");
  ASSERT_EQ(c.rows.size(), 8u);
  EXPECT_EQ(c.rows.front()[c.col("gains.C1")], "2");
  EXPECT_EQ(c.rows.front()[c.col("gains.C2")], "0.01");
  EXPECT_EQ(c.rows.back()[c.col("gains.C1")], "4.1");
  EXPECT_EQ(c.rows.back()[c.col("gains.C2")], "0.03");
  for (std::size_t k = 0; k < 8; ++k) {
    EXPECT_NEAR(c.num(k, "gains.C1"), 2.0 + 2.1 * static_cast<double>(k) / 7.0, 1e-14);
    EXPECT_NEAR(c.num(k, "gains.C2"), 0.01 + 0.02 * static_cast<double>(k) / 7.0, 1e-16);
  }
}

TEST_F(sweep, CenteredHasTheCenterAndKStepsEachWayAlongEveryAxis) {
  const Csv c = sweep_csv("--method centered --center 'C1=4,mu=0.5,l2=50' --step-sizes 'C1=0.5,mu=0.1,l2=5' "
                          "--steps-per-axis 2 --responses ok");
  const std::size_t d = 3, k = 2;
  ASSERT_EQ(c.rows.size(), 2 * k * d + 1);
  const std::vector<std::string> names{"gains.C1", "gains.mu", "gains.l2"};
  const std::vector<double> center{4, 0.5, 50}, step{0.5, 0.1, 5};
  for (std::size_t i = 0; i < d; ++i) EXPECT_EQ(c.num(0, names[i]), center[i]);
  std::map<std::size_t, std::set<long>> offsets;  // axis -> step multiples seen
  for (std::size_t r = 1; r < c.rows.size(); ++r) {
    int moved = 0;
    for (std::size_t i = 0; i < d; ++i) {
      const double x = c.num(r, names[i]);
      if (x == center[i]) continue;
      ++moved;
      const double m = (x - center[i]) / step[i];
      EXPECT_NEAR(m, std::round(m), 1e-9);
      offsets[i].insert(std::lround(m));
    }
    EXPECT_EQ(moved, 1) << "row " << r << " moves exactly one parameter";
  }
  for (std::size_t i = 0; i < d; ++i) EXPECT_EQ(offsets[i], (std::set<long>{-2, -1, 1, 2})) << names[i];
}

TEST_F(sweep, LhsHasOneSamplePerStratumInEveryDimensionAndDependsOnlyOnTheSeed) {
  const std::string args = "--method lhs --bounds 'C1=2:6,C2=0.01:0.04,mu=0.2:2' --samples 25 --responses ok";
  const Csv a = sweep_csv(args + " --seed 7 --jobs 1", "a");
  ASSERT_EQ(a.rows.size(), 25u);
  const std::vector<std::string> names{"gains.C1", "gains.C2", "gains.mu"};
  const std::vector<double> lo{2, 0.01, 0.2}, hi{6, 0.04, 2};
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::vector<int> per_stratum(25, 0);
    for (std::size_t r = 0; r < 25; ++r) {
      const double x = a.num(r, names[i]);
      ASSERT_GE(x, lo[i]);
      ASSERT_LE(x, hi[i]);
      const auto s = static_cast<std::size_t>(std::floor((x - lo[i]) / (hi[i] - lo[i]) * 25.0));
      ++per_stratum.at(std::min<std::size_t>(s, 24));
    }
    EXPECT_EQ(per_stratum, std::vector<int>(25, 1)) << names[i];
  }
  EXPECT_EQ(sweep_csv(args + " --seed 7 --jobs 2", "b").rows, a.rows) << "same seed, same points";
  const Csv c = sweep_csv(args + " --seed 8", "c");
  std::size_t same = 0;
  for (std::size_t r = 0; r < 25; ++r) same += c.rows[r][1] == a.rows[r][1];
  EXPECT_LT(same, 3u) << "another seed gives other points";
}

TEST_F(sweep, ListPointsInlineAndFromAFileAreTheSame) {
  std::ofstream(dir_ / "points.csv") << "# a comment\ngains.C1, C2\n2,0.01\n\n4,0.02\n8,0.04\n";
  const Csv f = sweep_csv("--method list --points-file points.csv --responses final_distance", "file");
  const Csv i = sweep_csv("--method list --points 'C1=2,C2=0.01; C2=0.02,C1=4; C1=8,gains.C2=0.04' "
                          "--responses final_distance",
                          "inline");
  ASSERT_EQ(f.rows.size(), 3u);
  EXPECT_EQ(f.header, i.header);
  EXPECT_EQ(f.rows, i.rows);
  EXPECT_EQ(f.rows[1][1], "4");
  EXPECT_EQ(f.rows[1][2], "0.02");
}

TEST_F(sweep, ResponsesEqualThoseOfADirectFlightWithTheSameParameters) {
  const Csv c = sweep_csv("--method grid --bounds 'gains.C2=0.005:0.04,gains.mu=0.3:2' --partitions 2 "
                          "--init.random=true --sim.seed=4");
  ASSERT_EQ(c.rows.size(), 9u);
  for (const std::size_t r : {std::size_t(1), std::size_t(8)}) {
    Config cfg;
    apply_scenario(cfg, "horizontal");
    cfg.sim.tf = 6;
    cfg.init.random = true;
    cfg.sim.seed = 4;
    *find_param("gains.C2")->number(cfg) = c.num(r, "gains.C2");
    *find_param("gains.mu")->number(cfg) = c.num(r, "gains.mu");
    const Summary s = run_flight(cfg);
    EXPECT_EQ(c.rows[r][c.col("status")], to_string(s.status));
    std::size_t present = 0;
    for (const auto& m : metric_names()) {
      const auto v = summary_metric(s, m);
      EXPECT_EQ(c.rows[r][c.col(m)], v ? format_number(*v) : std::string()) << "row " << r << " " << m;
      present += v.has_value();
    }
    EXPECT_GT(present, 10u);
    EXPECT_NE(c.rows[r][c.col("final_distance")], "0");
  }
}

TEST_F(sweep, BadInputIsRefusedWithANamedMessageAndNoOutputDirectory) {
  struct Bad {
    std::string args, message;
  };
  const std::vector<Bad> cases{
      {"--method grid --bounds 'gains.nope=1:2' --partitions 2", "unknown parameter 'gains.nope'"},
      {"--method list --points 'nope=1'", "unknown parameter 'nope'"},
      {"--method grid --bounds 'sim.seed=1:2' --partitions 2", "'sim.seed' is not a numeric parameter"},
      {"--method vector --from 'target.q=1' --to 'target.q=2' --steps 2", "'target.q' is not a numeric parameter"},
      {"--method grid --bounds 'gains.C1=5:1' --partitions 2",
       "--bounds: lower bound 5 above upper bound 1 for gains.C1"},
      {"--method lhs --bounds 'C1=1:5' --samples 0", "--samples: must be at least 1"},
      {"--method lhs --bounds 'C1=1:5' --responses 'ok,foo'", "unknown response 'foo'"},
      {"--method lhs --bounds 'C1=1:5' --responses 'foo'", "valid: time_to_target, first_arrival"},
      {"--method grid --bounds 'C1=1:5' --partitions 0", "--partitions: must be at least 1"},
      {"--method grid --bounds 'C1=1:5'", "--method grid needs --partitions"},
      {"--method lhs --bounds 'C1=1:5' --steps 3", "--steps is not used by --method lhs"},
      {"--method list --points 'C1=2' --samples 5", "--samples is not used by --method list (it is for --method lhs)"},
      {"--method list --points 'C1=1; C2=0.1'", "must name the same parameters"},
      {"--method list --points 'C1=abc'", "--gains.C1: expected a number, got 'abc'"},
      {"--method list --points 'C1=-1'", "--gains.C1: must be positive"},
      {"--method list --points-file missing.csv", "--points-file: cannot open"},
      {"--method vector --from 'C1=1' --to 'C2=2' --steps 2", "--to: must name the same parameters as --from"},
      {"--method centered --center 'C1=1' --step-sizes 'C1=0' --steps-per-axis 1", "--step-sizes: must be positive"},
      {"--method nope", "unknown method 'nope'"},
      {"--bounds 'C1=1:5'", "--method is required"},
  };
  for (const auto& b : cases) {
    const Result r = run("sweep " + b.args + " " + kBase + " --out out");
    EXPECT_EQ(r.code, 2) << b.args;
    EXPECT_NE(r.err.find(b.message), std::string::npos) << b.args << "\n  stderr: " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << b.args;
    EXPECT_FALSE(fs::exists(dir_ / "out.partial")) << b.args;
  }
}

TEST_F(sweep, ResumingWithADifferentConfigurationIsRefusedAndTouchesNothing) {
  ASSERT_EQ(run("sweep --method list --points C1=3 --scenario horizontal --sim.tf=1 --quiet --out out").code, 0);
  const std::string old_csv = read_file(dir_ / "out" / "sweep.csv");
  const std::string study = "sweep --method grid --bounds 'C1=2:6,mu=0.3:2' --partitions 60 --scenario horizontal "
                            "--sim.tf=30 --jobs 2 --quiet --out out";
  ASSERT_TRUE(kill_midway(study, dir_ / "out.partial" / "points-r0.log", 50));
  const std::string fp = read_file(dir_ / "out.partial" / "fingerprint");
  const std::string log = read_file(dir_ / "out.partial" / "points-r0.log");
  std::string other_grid = study;
  other_grid.replace(other_grid.find("--partitions 60"), 15, "--partitions 59");
  for (const std::string& args : {study + " --responses ok", study + " --gains.C2=0.03", other_grid}) {
    const std::string& changed = args;
    const Result r = run(args);
    EXPECT_EQ(r.code, 2) << changed;
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("different configuration"), std::string::npos) << r.err;
    EXPECT_EQ(read_file(dir_ / "out.partial" / "fingerprint"), fp);
    EXPECT_EQ(read_file(dir_ / "out.partial" / "points-r0.log"), log);
    EXPECT_EQ(read_file(dir_ / "out" / "sweep.csv"), old_csv);
  }
}

}  // namespace
}  // namespace varp
