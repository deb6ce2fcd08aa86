// Every catalog scenario reaches its target within its final time with realizable rotor speeds;
// the impulse scenarios recover.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"

namespace varp {
namespace {

class CatalogScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(CatalogScenario, ReachesTargetWithinFinalTimeWithRealizableRotorSpeeds) {
  const Config c = scenario_config(GetParam());
  const Summary s = run_flight(c);
  std::printf("%-24s status=%s ttt=%s first=%s final=%.3g tilt=%.3g peak=%.4g w=[%.1f, %.1f] real=%d reached=%d hdot=%.2g\n",
              GetParam().c_str(), to_string(s.status),
              s.time_to_target ? std::to_string(*s.time_to_target).c_str() : "null",
              s.first_arrival ? std::to_string(*s.first_arrival).c_str() : "null", s.final_distance,
              s.max_tilt_deg, s.peak_effort, s.min_rotor_speed, s.max_rotor_speed, s.realizable,
              s.targets_reached, s.max_hdot_torque);
  ASSERT_EQ(s.status, FlightStatus::ok) << s.reason;
  EXPECT_TRUE(s.realizable);
  if (c.target.mode == TargetMode::timed) {
    // Random shifts: the drone need not reach every target, but it settles on the last one.
    EXPECT_TRUE(s.time_to_target.has_value());
  } else {
    ASSERT_TRUE(s.time_to_target.has_value()) << "final distance " << s.final_distance;
    EXPECT_LT(*s.time_to_target, c.sim.tf);
    EXPECT_EQ(s.targets_reached, static_cast<int>(c.target.list.size() + 1));
  }
  EXPECT_LT(s.final_distance, c.sim.arrive_tol);
}

// The paper's Fig. 12 claim: an impulse after arrival pushes the drone away and it comes back.
TEST(CatalogImpulse, ImpulseAfterArrivalPushesTheDroneAwayAndItSettlesAgain) {
  const Config c = scenario_config("impulse-after-arrival");
  ASSERT_EQ(c.disturbance.impulses.size(), 1u);
  const double t_hit = c.disturbance.impulses[0].t_hit;
  const Summary s = run_flight(c);
  ASSERT_EQ(s.status, FlightStatus::ok) << s.reason;
  ASSERT_TRUE(s.first_arrival && s.time_to_target);
  EXPECT_LT(*s.first_arrival, t_hit);   // it had arrived before the hit
  EXPECT_GT(*s.time_to_target, t_hit);  // the hit undid the settling ...
  EXPECT_LT(s.final_distance, c.sim.arrive_tol);  // ... and it settled again
}

// Each impulse changes the flight (so the impulse scenarios test recovery, not nothing): an impulse
// of ~3.9 N for one 0.01 s step changes the velocity by ~0.06 m/s, i.e. centimetres within a second.
struct PositionLog : TrajectorySink {
  std::vector<std::pair<double, Vec3>> q_t;
  void row(const FlightSample& s) override { q_t.emplace_back(s.t, q(s.x)); }
};

TEST(CatalogImpulse, EveryImpulseMovesTheDroneOffItsUndisturbedPath) {
  for (const char* name : {"impulse-single", "impulse-double", "impulse-after-arrival"}) {
    Config c = scenario_config(name);
    PositionLog disturbed, calm;
    run_flight(c, &disturbed);
    const auto impulses = c.disturbance.impulses;
    c.disturbance.impulses.clear();
    run_flight(c, &calm);
    ASSERT_EQ(disturbed.q_t.size(), calm.q_t.size()) << name;
    double before = 0.0, after = 0.0;
    for (std::size_t k = 0; k < calm.q_t.size(); ++k) {
      const double dev = (disturbed.q_t[k].second - calm.q_t[k].second).norm();
      (calm.q_t[k].first <= impulses.front().t_hit ? before : after) = std::max(
          calm.q_t[k].first <= impulses.front().t_hit ? before : after, dev);
    }
    EXPECT_EQ(before, 0.0) << name;  // identical until the first hit
    EXPECT_GT(after, 0.01) << name;  // then at least a centimetre off
  }
}

// Random initial conditions are a function of the seed only.
TEST(CatalogRandom, RandomInitialConditionsRepeatForASeedAndChangeWithIt) {
  Config a = scenario_config("above-random"), b = a, c = a;
  c.sim.seed = a.sim.seed + 1;
  const State xa = initial_state(a), xb = initial_state(b), xc = initial_state(c);
  EXPECT_EQ(xa.R, xb.R);
  EXPECT_EQ(xa.x, xb.x);
  EXPECT_GT((xa.R - xc.R).norm(), 1e-6);
  // Within the documented distribution.
  const double tilt = std::acos(std::clamp(xa.R(2, 2), -1.0, 1.0)) * 180.0 / so3::kPi;
  EXPECT_LE(tilt, a.init.tilt_max_deg + 1e-9);
  EXPECT_LE(W(xa).norm(), a.init.omega_max);
  EXPECT_LE(v(xa).norm(), a.init.v_max);
}

// The four random-initial-condition scenarios are four different draws (not one seed reused).
TEST(CatalogRandom, RandomScenariosStartFromDistinctStates) {
  const char* names[] = {"above-random", "below-random", "horizontal-random", "vertical-random"};
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      const State a = initial_state(scenario_config(names[i])), b = initial_state(scenario_config(names[j]));
      EXPECT_GT((a.R - b.R).norm() + (a.x.head<3>() - b.x.head<3>()).norm(), 1e-3)
          << names[i] << " vs " << names[j];
    }
}

// Timed shifts: drawn from the seed, with gaps in [gap_min, gap_max].
TEST(CatalogShift, RandomShiftTimesAreSeededAndWithinTheGapBounds) {
  const Config c = scenario_config("shift-random-1");
  const FlightEnvironment l1 = flight_environment(c), l2 = flight_environment(c);
  ASSERT_EQ(l1.targets.switch_times.size(), c.target.list.size());
  EXPECT_EQ(l1.targets.switch_times, l2.targets.switch_times);
  double prev = 0.0;
  for (double t : l1.targets.switch_times) {
    EXPECT_GE(t - prev, c.target.gap_min);
    EXPECT_LE(t - prev, c.target.gap_max);
    prev = t;
  }
  Config d = c;
  d.sim.seed += 1;
  EXPECT_NE(flight_environment(d).targets.switch_times, l1.targets.switch_times);
}

// With the default vehicle (physical spin signs, 0.05 s motor lag, band [100, 500] rad/s), the
// paper's law and the standard geometric controller both settle every catalog flight on the rotors
// plant (with eq. (26)'s spin signs the geometric controller tips over: the default must not).
class CatalogOnRotors : public ::testing::TestWithParam<std::string> {};

TEST_P(CatalogOnRotors, ThePapersLawAndTheGeometricControllerSettleWithTheDefaultVehicle) {
  for (const char* law : {"double-varp", "geometric-se3"}) {
    Config c = scenario_config(GetParam());
    c.controller.plant = "rotors";
    c.controller.law = law;
    const Summary s = run_flight(c);
    EXPECT_EQ(s.status, FlightStatus::ok) << law << ": " << s.reason;
    EXPECT_TRUE(s.met_target()) << law << ": final distance " << s.final_distance;
    EXPECT_LT(s.max_tilt_deg, 60.0) << law;
  }
}

std::vector<std::string> names() {
  std::vector<std::string> v;
  for (const auto& s : scenario_catalog()) v.push_back(s.name);
  return v;
}

std::string scenario_test_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param;
  for (auto& ch : n)
    if (ch == '-') ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Catalog, CatalogScenario, ::testing::ValuesIn(names()), scenario_test_name);
INSTANTIATE_TEST_SUITE_P(Catalog, CatalogOnRotors, ::testing::ValuesIn(names()), scenario_test_name);

}  // namespace
}  // namespace varp
