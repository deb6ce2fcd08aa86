// Flights among obstacles and forbidden attitudes (docs/obstacles.md), against closed forms:
//  - a straight constant-velocity flight's min_clearance is min_t |q0 + v0 t - c| - radius -
//    body_radius, found on the chords between accepted states (a coarse step misses nothing), and
//    a line that hits an obstacle stops with status collision at the time it enters it;
//  - head on (start, sphere centre and target on one line) the flight stays on the line and is
//    trapped where the attraction C2 G |eps| equals the repulsion Cr exp(-s / lr);
//  - a flight whose attitude would pass through a forbidden attitude keeps away from it;
//  - trajectory.csv has a clearance column with obstacles only.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/summary.hpp"
#include "varp/sim/trajectory_csv.hpp"

namespace varp {
namespace obstacle_flight_test {

struct Rows final : TrajectorySink {
  std::vector<FlightSample> rows;
  void row(const FlightSample& s) override { rows.push_back(s); }
};

/// Level, no drag, no attitude attraction and (almost) no positional steering, eps_z = 0: eta = 1
/// and the drone coasts at v0 along x. Obstacles of strength 0 (measured, not felt).
Config coasting_flight(double dt) {
  Config c;
  c.vehicle.drag = Vec3::Zero();
  c.gains.C1 = 0.0;
  c.gains.C2 = 1e-300;  // 0 would make the throttle's f_rep,z / C2 undefined; this is 0 in effect
  c.init.q = Vec3::Zero();
  c.init.v = Vec3(1.0, 0.0, 0.0);
  c.target.q = Vec3(20.0, 0.0, 0.0);
  c.obstacles.Cr = 0.0;
  c.sim.dt = dt;
  c.sim.tf = 10.0;
  c.sim.record_every = 1;
  return c;
}

/// The number after `key` in a text ("at t = 4.7 s" -> 4.7 for key "at t = ").
double number_after(const std::string& text, const std::string& key) {
  const auto k = text.find(key);
  return k == std::string::npos ? std::nan("") : std::stod(text.substr(k + key.size()));
}

TEST(ObstacleFlight, MinClearanceOfAStraightFlightIsTheClosedFormOnTheChords) {
  // Closest approach at t = 5.1 s, between the states at 5.0 and 5.25: the states alone would see
  // sqrt(0.1^2 + 1) - 0.63 = 0.375, the chord the exact 1 - 0.63 = 0.37.
  Config c = coasting_flight(0.25);
  set_param(c, "obstacles.spheres", "5.1,1,0,0.3; 30,0,5,1");
  const Summary s = run_flight(c);
  ASSERT_EQ(s.status, FlightStatus::ok) << s.reason;
  ASSERT_TRUE(s.min_clearance.has_value());
  EXPECT_NEAR(s.min_clearance->m, 1.0 - 0.3 - 0.33, 1e-9);
  EXPECT_EQ(s.min_clearance->obstacle, 0);
  EXPECT_NEAR(s.min_clearance->t_s, 5.1, 1e-9);
  EXPECT_EQ(*summary_metric(s, "min_clearance"), s.min_clearance->m);
  EXPECT_FALSE(summary_metric(s, "min_forbidden_distance").has_value());
}

TEST(ObstacleFlight, AStraightFlightThroughAnObstacleCollidesWhereTheLineEntersIt) {
  Config c = coasting_flight(0.25);
  set_param(c, "obstacles.spheres", "30,0,5,1; 5.1,0.5,0,0.3");
  const Summary s = run_flight(c);
  ASSERT_EQ(s.status, FlightStatus::collision) << s.reason;
  // |(x - 5.1, 0.5)| = 0.3 + 0.33 at x = 5.1 - sqrt(0.63^2 - 0.5^2).
  const double t_hit = 5.1 - std::sqrt(0.63 * 0.63 - 0.25);
  EXPECT_NEAR(number_after(s.reason, "at t = "), t_hit, 1e-5) << s.reason;
  EXPECT_EQ(s.reason.rfind("collision with obstacle 1 (obstacles.spheres item 2", 0), 0u) << s.reason;
  EXPECT_GE(s.t_end, t_hit);
  EXPECT_LT(s.t_end, t_hit + c.sim.dt);
  ASSERT_TRUE(s.min_clearance.has_value());
  EXPECT_LT(s.min_clearance->m, 0.0);
  EXPECT_EQ(s.min_clearance->obstacle, 1);
}

/// The stall point of the head-on layout: x where C2 exp(-eps^2 / l2) eps = Cr exp(-s / lr),
/// eps = x_t - x, s = x_c - x - radius - body_radius, by bisection on [x0, x_c - rho].
double stall_point(const Gains& g, double x0, double x_c, double x_t, double rho, double Cr, double lr) {
  const auto balance = [&](double x) {
    const double eps = x_t - x, s = x_c - x - rho;
    return g.C2 * std::exp(-eps * eps / g.l2) * eps - Cr * std::exp(-s / lr);
  };
  double lo = x0, hi = x_c - rho;  // attraction wins at lo, repulsion at hi
  for (int i = 0; i < 200; ++i) (balance(0.5 * (lo + hi)) > 0.0 ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

// Exactly head on nothing breaks the symmetry in y, and z moves by round-off only (the stall point
// is a saddle of U across the line, so that round-off grows, slowly). The damped law creeps into
// the stall point: with a tight speed criterion it stops within millimetres of it. The paper's law
// (kv = 0, damped horizontally by the drag alone) swings about it and settles more slowly; its stall
// is detected with the default criterion (a longer range lr = 0.5 m keeps it off the saddle's
// unstable side long enough).
TEST(ObstacleFlight, HeadOnTheFlightStaysOnTheLineAndIsTrappedWhereAttractionEqualsRepulsion) {
  for (const char* law : {"double-varp-damped", "double-varp"}) {
    Config c;
    c.controller.law = law;
    c.target.q = Vec3(8.0, 0.0, 0.0);
    const bool paper = std::string(law) == "double-varp";
    set_param(c, "obstacles.spheres", paper ? "4,0,0,0.5,1,0.5" : "4,0,0,0.5");
    c.sim.tf = 300.0;
    c.sim.record_every = 50;
    if (!paper) c.sim.trap_speed = 1e-4;  // a tight criterion: the stop is at the stall point
    Rows log;
    const Summary s = run_flight(c, &log);
    ASSERT_EQ(s.status, FlightStatus::trapped) << law << ": " << s.reason;
    const Sphere o = c.obstacles.resolved()[0];
    const double x_stall = stall_point(c.gains, 0.0, 4.0, 8.0, 0.5 + c.vehicle.body_radius, o.Cr, o.lr_m);
    const Vec3 q_end = q(log.rows.back().x);
    EXPECT_NEAR(q_end.x(), x_stall, paper ? 0.01 : 1e-3) << law << ": " << s.reason;
    for (const FlightSample& r : log.rows) {
      EXPECT_EQ(q(r.x).y(), 0.0);
      EXPECT_LT(std::fabs(q(r.x).z()), 1e-4);  // round-off, grown on the saddle
    }
    EXPECT_GT(s.min_clearance->m, 0.0);
    EXPECT_NE(s.reason.find("trapped at t = "), std::string::npos);
    std::printf("%s: %s; stall point x = %.6f m\n", law, s.reason.c_str(), x_stall);
  }
}

/// The stall point under a sphere on the vertical line to a target above it: z where the
/// throttle's drive eps_z + f_rep,z / C2 vanishes (eq. 63 with the field, no Gaussian),
/// C2 (z_t - z) = Cr exp(-s / lr), s = z_c - z - radius - body_radius, by bisection.
double vertical_stall_point(const Gains& g, double z0, double z_c, double z_t, double rho, double Cr, double lr) {
  const auto drive = [&](double z) { return g.C2 * (z_t - z) - Cr * std::exp(-(z_c - z - rho) / lr); };
  double lo = z0, hi = z_c - rho;  // the throttle climbs at lo, descends at hi
  for (int i = 0; i < 200; ++i) (drive(0.5 * (lo + hi)) > 0.0 ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

// A sphere straight above the start, the target 10 m up beyond it: the flight stays on the vertical
// (nothing tilts it) and the throttle stalls it under the sphere, 8.4 m from the target, where the
// positional Gaussian G = 0.25 would hide the balance from a test on C2 G eps + f_rep alone.
TEST(ObstacleFlight, UnderASphereTheThrottleStallsTheFlightWhereItsVerticalDriveVanishes) {
  Config c;
  c.controller.law = "double-varp-damped";  // kv damps the climb: the paper's law would overshoot into it
  c.target.q = Vec3(0.0, 0.0, 10.0);
  set_param(c, "obstacles.spheres", "0,0,3,0.5");
  c.sim.tf = 300.0;
  c.sim.record_every = 50;
  c.sim.trap_speed = 1e-4;  // a tight criterion: the stop is at the stall point
  Rows log;
  const Summary s = run_flight(c, &log);
  ASSERT_EQ(s.status, FlightStatus::trapped) << s.reason;
  const Sphere o = c.obstacles.resolved()[0];
  const double z_stall = vertical_stall_point(c.gains, 0.0, 3.0, 10.0, 0.5 + c.vehicle.body_radius, o.Cr, o.lr_m);
  const Vec3 q_end = q(log.rows.back().x);
  EXPECT_NEAR(q_end.z(), z_stall, 1e-3) << s.reason;
  EXPECT_GT(10.0 - z_stall, 4.5);  // beyond the reach of the Gaussian balance (G < 2/3)
  for (const FlightSample& r : log.rows) EXPECT_EQ(q(r.x).head<2>().norm(), 0.0);
  EXPECT_GT(s.min_clearance->m, 0.0);
}

// Offset from the line by 0.3 m, the default strength and range carry both double-varp laws past the
// sphere to their target, clear of it.
TEST(ObstacleFlight, WithTheDefaultsBothVarpLawsPassASphereBetweenStartAndTarget) {
  for (const char* law : {"double-varp", "double-varp-damped"}) {
    Config c;
    c.controller.law = law;
    c.target.q = Vec3(8.0, 0.0, 0.0);
    set_param(c, "obstacles.spheres", "4,0.3,0,0.5");
    c.sim.tf = 200.0;
    const Summary s = run_flight(c);
    ASSERT_EQ(s.status, FlightStatus::ok) << law << ": " << s.reason;
    EXPECT_TRUE(s.time_to_target.has_value()) << law;
    EXPECT_GT(s.min_clearance->m, 0.05) << law;
    std::printf("%s: min clearance %.3f m at t = %.2f s, settled at %.2f s\n", law, s.min_clearance->m,
                s.min_clearance->t_s, *s.time_to_target);
  }
}

// The attitude goes from Exp(0.3 e_x) back to level; the forbidden attitude lies near the middle of
// that path. Measured without repulsion (attitude.Cr = 0) the flight passes close to it; with the
// default repulsion it keeps a clear distance.
TEST(ObstacleFlight, AFlightThatWouldPassThroughAForbiddenAttitudeKeepsAway) {
  Config c;
  c.init.rotvec = Vec3(0.3, 0.0, 0.0);
  c.sim.tf = 20.0;
  set_param(c, "attitude.forbidden", "0.15,0.01,0");
  Config off = c;
  off.attitude.Cr = 0.0;
  const Summary s_off = run_flight(off), s_on = run_flight(c);
  ASSERT_TRUE(s_off.min_forbidden_distance && s_on.min_forbidden_distance);
  std::printf("min distance to the forbidden attitude: %.4f rad without repulsion, %.4f rad with\n",
              s_off.min_forbidden_distance->rad, s_on.min_forbidden_distance->rad);
  EXPECT_LT(s_off.min_forbidden_distance->rad, 0.03);
  EXPECT_GT(s_on.min_forbidden_distance->rad, 0.1);
  EXPECT_EQ(*summary_metric(s_on, "min_forbidden_distance"), s_on.min_forbidden_distance->rad);
}

TEST(ObstacleFlight, TrajectoryCsvHasAClearanceColumnWithObstaclesOnly) {
  const auto dir = std::filesystem::temp_directory_path();
  for (const bool with : {false, true}) {
    Config c = coasting_flight(0.5);
    c.sim.tf = 2.0;
    if (with) set_param(c, "obstacles.spheres", "5,1,0,0.3");
    const auto file = dir / ("varp_obstacle_csv_" + std::to_string(with) + ".csv");
    {
      CsvTrajectoryWriter w(file, c.obstacles.any());
      run_flight(c, &w);
      w.close();
    }
    std::ifstream in(file);
    std::string header, first;
    std::getline(in, header);
    std::getline(in, first);
    EXPECT_EQ(header, trajectory_csv_header(with));
    const bool ends = header.size() >= 10 && header.substr(header.size() - 10) == ",clearance";
    EXPECT_EQ(ends, with);
    if (with) {
      EXPECT_NEAR(std::stod(first.substr(first.rfind(',') + 1)), std::hypot(5.0, 1.0) - 0.63, 1e-12);
    }
    std::filesystem::remove(file);
  }
}

}  // namespace obstacle_flight_test
}  // namespace varp
