// `varp optimize`'s objective and constraints against closed forms: a drone that hovers at rest
// far from its target (the positional potential's Gaussian underflows to exactly 0 there, so
// nothing moves it) has a known time measure, miss penalty and stop penalty; a start tilt that
// only decays gives the tilt constraint; and searches whose unconstrained optimum leaves the rotor
// band or the tilt bound must end on that bound, not beyond it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "run_varp.hpp"

namespace varp {
namespace {

using namespace testing_support;

class OptimizeObjective : public VarpCommandTest {
 protected:
  /// The history.csv of `varp optimize ARGS --out DIR` (asserts success).
  std::vector<std::vector<std::string>> history(const std::string& args, const std::string& dir = "opt") {
    const CommandResult r = run("optimize " + args + " --validate 0 --quiet --out " + dir);
    EXPECT_EQ(r.code, 0) << r.err;
    header_ = fields(lines(file(dir + "/history.csv")).at(0));
    std::vector<std::vector<std::string>> rows;
    const auto ls = lines(file(dir + "/history.csv"));
    for (std::size_t i = 1; i < ls.size(); ++i) rows.push_back(fields(ls[i]));
    return rows;
  }
  /// A numeric cell of a history row by column name.
  double cell(const std::vector<std::string>& row, const std::string& name) const {
    for (std::size_t i = 0; i < header_.size(); ++i)
      if (header_[i] == name) return std::stod(row.at(i));
    ADD_FAILURE() << "no column " << name;
    return std::nan("");
  }
  std::vector<std::string> header_;
};

// 100 m from the target with l2 = 1 m^2: exp(-|eps|^2 / l2) = exp(-1e4) is 0 in double precision,
// so tau_2 = 0, the throttle is exp(0) = 1 (the target is level with the drone) and a drone at rest,
// level, stays at rest: |q_t - q| = 100 m for the whole flight.
const std::string kHoverFar = "--scenarios horizontal --target.q=100,0,0 --gains.l2=1 --sim.tf=10 --params gains.C1";

TEST_F(OptimizeObjective, ItaeOfAHoverAtAFixedDistanceIsTheDistanceTimesHalfTheFinalTimeSquared) {
  const auto h = history(kHoverFar + " --time-measure itae --budget 1");
  ASSERT_EQ(h.size(), 1u);
  EXPECT_NEAR(cell(h[0], "time"), 100.0 * 10.0 * 10.0 / 2.0, 1e-9);  // int_0^T t d dt = d T^2 / 2
  EXPECT_EQ(cell(h[0], "effort"), 0.0);
  EXPECT_NEAR(cell(h[0], "objective"), 5000.0, 1e-9);
}

TEST_F(OptimizeObjective, AFlightThatNeverSettlesCostsTheFinalTimePlusTenSecondsPerMetre) {
  const auto h = history(kHoverFar + " --budget 1");
  EXPECT_EQ(cell(h[0], "time"), 10.0 + 10.0 * 100.0);
  EXPECT_EQ(cell(h[0], "settled"), 0.0);
  EXPECT_EQ(cell(h[0], "feasible"), 1.0);
}

// Upside down at t = 0 (rotation of 2.5 rad about x): the flight stops at once, 100 m away.
TEST_F(OptimizeObjective, AFlightThatStopsCostsTwiceTheFinalTimePlusTenSecondsPerMetreAndIsInfeasible) {
  const auto h = history(kHoverFar + " --init.rotvec=2.5,0,0 --budget 1");
  EXPECT_EQ(cell(h[0], "time"), 2.0 * 10.0 + 10.0 * 100.0);
  EXPECT_EQ(cell(h[0], "c_stopped"), 1.0);
  EXPECT_NEAR(cell(h[0], "c_r33"), -std::cos(2.5), 1e-15);  // -min R33 of the stopping state
  EXPECT_EQ(cell(h[0], "feasible"), 0.0);
  // The smooth measure holds the stopped flight's last distance to sim.tf: 100 m x T^2 / 2.
  const auto hi = history(kHoverFar + " --init.rotvec=2.5,0,0 --time-measure itae --budget 1", "opt2");
  EXPECT_NEAR(cell(hi[0], "time"), 5000.0, 1e-9);
}

// Two hovering flights with final times 90 s and 150 s: miss penalties 1090 and 1150.
TEST_F(OptimizeObjective, MeanAndWorstAggregatesAreTheMeanAndTheLargestFlightObjective) {
  const std::string set = "--scenarios horizontal,shift-on-approach-1 --target.q=100,0,0 --target.list '' "
                          "--target.mode=fixed --gains.l2=1 --params gains.C1 --budget 1";
  const auto mean = history(set + " --aggregate mean", "mean");
  const auto worst = history(set + " --aggregate worst", "worst");
  EXPECT_EQ(cell(mean[0], "objective"), (1090.0 + 1150.0) / 2.0);
  EXPECT_EQ(cell(worst[0], "objective"), 1150.0);
}

// A start tilt of 0.3 rad that the attitude potential only reduces: the largest tilt is the initial
// one, 0.3 x 180 / pi deg, and c_tilt = that - bound.
TEST_F(OptimizeObjective, TheTiltConstraintIsTheLargestTiltMinusTheBound) {
  const auto h = history(kHoverFar + " --init.rotvec=0.3,0,0 --max-tilt 10 --budget 1");
  EXPECT_NEAR(cell(h[0], "c_tilt"), 0.3 * 180.0 / M_PI - 10.0, 1e-12);
  EXPECT_EQ(cell(h[0], "feasible"), 0.0);
  const auto ok = history(kHoverFar + " --init.rotvec=0.3,0,0 --max-tilt 20 --budget 1", "opt2");
  EXPECT_NEAR(cell(ok[0], "c_tilt"), 0.3 * 180.0 / M_PI - 20.0, 1e-12);
  EXPECT_EQ(cell(ok[0], "feasible"), 1.0);
}

// COBYLA's first step from the start u0 is u0 + 0.1 on the unit interval: on a log scale the gain
// becomes x0 (hi/lo)^0.1, on a linear one x0 + 0.1 (hi - lo).
TEST_F(OptimizeObjective, TheFirstCobylaStepIsATenthOfTheUnitIntervalOnTheChosenScale) {
  const std::string set = "--scenarios horizontal --sim.tf=5 --params gains.C1=1:9 --algorithm LN_COBYLA --budget 3";
  const auto log = history(set, "log");
  const auto lin = history(set + " --linear gains.C1", "lin");
  ASSERT_GE(log.size(), 2u);
  ASSERT_GE(lin.size(), 2u);
  EXPECT_NEAR(cell(log[1], "gains.C1"), 4.0 * std::pow(9.0, 0.1), 1e-12);
  EXPECT_NEAR(cell(lin[1], "gains.C1"), 4.0 + 0.1 * 8.0, 1e-12);
}

/// splitmix64 of (seed, index), written out: the seed of random flight i.
std::uint64_t flight_seed(std::uint64_t seed, std::uint64_t i) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (i + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// --random N adds N flights of the random scenario with init.random and seeds derive_seed(--seed, i):
// each is the flight `varp simulate` flies with that seed (common random numbers).
TEST_F(OptimizeObjective, RandomFlightsAreTheRandomScenarioWithDerivedSeeds) {
  history("--scenarios none --random 2 --random-scenario above --seed 5 --budget 1");
  const auto rows = lines(file("opt/best_flights.csv"));
  ASSERT_EQ(rows.size(), 3u);
  for (std::uint64_t i = 0; i < 2; ++i) {
    const auto f = fields(rows[i + 1]);
    EXPECT_EQ(f[0], "above/rand" + std::to_string(i));
    EXPECT_EQ(f[2], std::to_string(flight_seed(5, i)));
    const std::string dir = "sim" + std::to_string(i);
    const CommandResult r = run("simulate --scenario above --init.random=true --sim.seed=" + f[2] + " --out " + dir);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string sum = file(dir + "/summary.json");
    EXPECT_NE(sum.find("\"time_to_target\": " + f[5] + ","), std::string::npos) << f[5] << "\n" << sum;
  }
}

// Pure time (ITAE) on the horizontal flight is best near C2 = 0.025, where the largest allocated
// rotor speed is above 319.25 rad/s; with w_max = 319.25 rad/s the optimum is where that speed
// meets the band. The search must end there (within 0.01 rad/s), not at the unconstrained optimum.
TEST_F(OptimizeObjective, TheSearchEndsOnTheRotorBandWhenTheUnconstrainedOptimumLeavesIt) {
  const auto h = history("--scenarios horizontal --w-effort 0 --time-measure itae --params gains.C2=0.005:0.5 "
                         "--gains.C2=0.01 --vehicle.w_max=319.25 --algorithm LN_COBYLA --budget 40");
  ASSERT_GE(h.size(), 10u);
  EXPECT_EQ(cell(h[0], "feasible"), 1.0);
  EXPECT_LE(cell(h.back(), "c_band"), 0.01) << "the search's last point leaves the band";
  EXPECT_LT(cell(h.back(), "objective"), 0.95 * cell(h[0], "objective"));
  const auto free = history("--scenarios horizontal --w-effort 0 --time-measure itae --params gains.C2=0.005:0.5 "
                            "--gains.C2=0.01 --algorithm LN_COBYLA --budget 40", "free");
  EXPECT_GT(cell(free.back(), "gains.C2"), cell(h.back(), "gains.C2") + 0.002)
      << "without the tighter band the optimum lies beyond it (the test's premise)";
}

// The same with the tilt bound: 1 degree is met near C2 = 0.0142.
TEST_F(OptimizeObjective, TheSearchEndsOnTheTiltBoundWhenTheUnconstrainedOptimumLeavesIt) {
  const auto h = history("--scenarios horizontal --w-effort 0 --time-measure itae --params gains.C2=0.005:0.5 "
                         "--gains.C2=0.01 --max-tilt 1 --algorithm LN_COBYLA --budget 40");
  EXPECT_LE(cell(h.back(), "c_tilt"), 1e-3) << "the search's last point exceeds the tilt bound";
  EXPECT_GE(cell(h.back(), "c_tilt"), -0.05) << "the optimum lies on the bound";
}

}  // namespace
}  // namespace varp
