// One vocabulary across the outputs (docs/metrics.md): the rotor speeds' rpm twins, the second effort
// measure (integrated_rotor_deviation, which counts thrust where integrated_effort counts attitude
// only) and the named success rules, checked against their definitions on real flights.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/summary.hpp"
#include "varp/sim/summary_json.hpp"

namespace varp {
namespace vocabulary_test {

constexpr double kRpmPerRadPerSecond = 60.0 / (2.0 * 3.141592653589793);

/// Every recorded row of a flight (record_every = 1: every accepted state).
struct EveryRow final : TrajectorySink {
  std::vector<FlightSample> rows;
  void row(const FlightSample& s) override { rows.push_back(s); }
};

/// The number written under "key" in a summary.json text (NaN if absent).
double json_number(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": (-?[0-9.eE+-]+)")))
    return std::numeric_limits<double>::quiet_NaN();
  return std::stod(m[1].str());
}

// The rms deviation from hover of four speeds: |d| when every rotor is off by d, and |a| when they
// are off by +a and -a in pairs (a torque at hover thrust, which the attitude effort also sees).
TEST(RotorDeviation, IsTheRootMeanSquareOffsetFromHover) {
  const double wh = 319.2;
  EXPECT_EQ(rotor_deviation(Vec4::Constant(wh), wh), 0.0);
  EXPECT_NEAR(rotor_deviation(Vec4::Constant(wh - 12.5), wh), 12.5, 1e-12);
  EXPECT_NEAR(rotor_deviation(Vec4(wh + 3.0, wh - 3.0, wh + 3.0, wh - 3.0), wh), 3.0, 1e-12);
  EXPECT_NEAR(rotor_deviation(Vec4(wh + 4.0, wh, wh, wh), wh), 2.0, 1e-12);  // sqrt(16 / 4)
}

// Starting on the target at rest, every rotor turns at the hover speed throughout: neither effort
// measure sees anything.
TEST(RotorDeviation, IsZeroForHoverAtRest) {
  Config c;  // init.q = target.q = 0, at rest, level
  c.sim.tf = 5.0;
  const Summary s = run_flight(c);
  ASSERT_EQ(s.status, FlightStatus::ok) << s.reason;
  EXPECT_LT(s.integrated_rotor_deviation, 1e-9);
  EXPECT_LT(s.integrated_effort, 1e-9);
  EXPECT_NEAR(s.min_rotor_speed, c.vehicle.hover_speed(), 1e-9);
  EXPECT_NEAR(s.max_rotor_speed, c.vehicle.hover_speed(), 1e-9);
}

// The blind spot of integrated_effort: a level vertical flight needs no torque, so its attitude
// effort is 0, but its rotors speed up and slow down together, which the second measure counts.
// With the four speeds equal it is the integral of |w - w_hover| over the rows (trapezoidal).
TEST(RotorDeviation, CountsTheThrustOfAVerticalFlightThatTheAttitudeEffortMisses) {
  Config c = scenario_config("vertical");
  c.sim.tf = 20.0;
  c.sim.record_every = 1;
  EveryRow log;
  const Summary s = run_flight(c, &log);
  ASSERT_EQ(s.status, FlightStatus::ok) << s.reason;
  EXPECT_LT(s.integrated_effort, 1e-9);
  const double wh = c.vehicle.hover_speed();
  double integral = 0.0, prev = 0.0;
  for (std::size_t k = 0; k < log.rows.size(); ++k) {
    const Vec4 w = log.rows[k].rpm / kRpmPerRadPerSecond;
    ASSERT_LT(w.maxCoeff() - w.minCoeff(), 1e-9 * wh) << "the rotors turn alike at t = " << log.rows[k].t;
    const double dev = std::fabs(w[0] - wh);
    if (k > 0) integral += 0.5 * (dev + prev) * (log.rows[k].t - log.rows[k - 1].t);
    prev = dev;
  }
  EXPECT_GT(s.integrated_rotor_deviation, 1.0);  // rad: a real manoeuvre, not round-off
  EXPECT_NEAR(s.integrated_rotor_deviation, integral, 1e-9 * integral);
}

// summary.json gives every rotor speed in rad/s and in rpm (eq. 70): the rpm field is the rad/s field
// times 60 / (2 pi), and the extreme speeds are those of trajectory.csv's rpm columns.
TEST(RotorSpeedUnits, SummaryRpmFieldsAreTheRadPerSecondFieldsTimes60Over2Pi) {
  Config c = scenario_config("above-random");
  c.sim.tf = 20.0;
  c.sim.record_every = 1;
  EveryRow log;
  const Summary s = run_flight(c, &log);
  ASSERT_EQ(s.status, FlightStatus::ok) << s.reason;
  ASSERT_TRUE(s.realizable);  // so every row's rpm is an allocated speed of the extremes
  const std::string json = summary_json(c, s);
  for (const auto& [rpm, rad] : {std::pair{"min_rpm", "min_rotor_speed"},
                                 std::pair{"max_rpm", "max_rotor_speed"},
                                 std::pair{"band_violation_rpm", "band_violation"}}) {
    const double w = json_number(json, rad), n = json_number(json, rpm);
    ASSERT_TRUE(std::isfinite(w) && std::isfinite(n)) << rad << " / " << rpm << " in " << json;
    EXPECT_NEAR(n, w * kRpmPerRadPerSecond, 1e-9 * std::fabs(n)) << rpm;
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const FlightSample& r : log.rows) {
    lo = std::min(lo, r.rpm.minCoeff());
    hi = std::max(hi, r.rpm.maxCoeff());
  }
  EXPECT_NEAR(json_number(json, "min_rpm"), lo, 1e-9 * lo);
  EXPECT_NEAR(json_number(json, "max_rpm"), hi, 1e-9 * hi);
  EXPECT_GT(hi - lo, 100.0);  // a flight whose rotors change speed
}

// The two named success rules: met_target = status ok and settled; met_target_within_limits adds
// realizable. Neither counts a stopped flight, even one that was inside the tolerance.
TEST(SuccessRule, NamedVariantsDifferOnlyByRealizability) {
  Summary s;
  s.time_to_target = 3.0;
  EXPECT_TRUE(succeeded(s, Success::met_target));
  EXPECT_TRUE(succeeded(s, Success::met_target_within_limits));
  s.realizable = false;
  EXPECT_TRUE(succeeded(s, Success::met_target));
  EXPECT_FALSE(succeeded(s, Success::met_target_within_limits));
  s.realizable = true;
  s.status = FlightStatus::diverged;
  EXPECT_FALSE(succeeded(s, Success::met_target));
  s.status = FlightStatus::ok;
  s.time_to_target.reset();
  EXPECT_FALSE(succeeded(s, Success::met_target));
  EXPECT_STREQ(to_string(Success::met_target), "met_target");
  EXPECT_STREQ(to_string(Success::met_target_within_limits), "met_target_within_limits");
}

// Every metric a sweep or an optimisation can ask for by name includes the new ones.
TEST(VocabularyMetrics, RegistryNamesTheRpmTwinsAndTheSecondEffort) {
  Summary s;
  s.max_rotor_speed = 2.0 * 3.141592653589793;  // 1 rev/s = 60 rpm
  s.integrated_rotor_deviation = 7.0;
  EXPECT_NEAR(*summary_metric(s, "max_rpm"), 60.0, 1e-12);
  EXPECT_EQ(*summary_metric(s, "integrated_rotor_deviation"), 7.0);
  EXPECT_EQ(*summary_metric(s, "min_rpm"), 0.0);
}

}  // namespace vocabulary_test
}  // namespace varp
