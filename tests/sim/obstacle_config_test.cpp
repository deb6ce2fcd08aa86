// The obstacle and forbidden-attitude parameters (docs/obstacles.md): their formats, the canonical
// text, and every bad input refused with the option and the item named.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "varp/control/hover_push.hpp"
#include "varp/control/repulsive_field.hpp"
#include "varp/lie/so3.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/parameters.hpp"

namespace varp {
namespace obstacle_config_test {

/// The ConfigError message of setting and validating name = value ("" if accepted).
std::string refusal(const std::vector<std::pair<std::string, std::string>>& settings) {
  Config c;
  try {
    for (const auto& [name, value] : settings) set_param(c, name, value);
    validate(c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string refusal(const std::string& name, const std::string& value) { return refusal({{name, value}}); }

TEST(ObstacleParameters, SpheresReadFourOrSixNumbersAndWriteThemBackCanonically) {
  Config c;
  set_param(c, "obstacles.spheres", " 3, 0, 0.5 ,1 ; -2,1,0,0.25,0.2,0.75");
  ASSERT_EQ(c.obstacles.spheres.size(), 2u);
  EXPECT_EQ(c.obstacles.spheres[0].c_W, Vec3(3, 0, 0.5));
  EXPECT_EQ(c.obstacles.spheres[0].radius_m, 1.0);
  EXPECT_FALSE(c.obstacles.spheres[0].Cr.has_value());
  EXPECT_EQ(*c.obstacles.spheres[1].Cr, 0.2);
  EXPECT_EQ(*c.obstacles.spheres[1].lr, 0.75);
  EXPECT_EQ(get_param(c, "obstacles.spheres"), "3,0,0.5,1; -2,1,0,0.25,0.2,0.75");
  // A sphere without its own strength takes the defaults when resolved, whatever the order set.
  set_param(c, "obstacles.Cr", "0.3");
  set_param(c, "obstacles.lr", "0.4");
  const auto r = c.obstacles.resolved();
  EXPECT_EQ(r[0].Cr, 0.3);
  EXPECT_EQ(r[0].lr_m, 0.4);
  EXPECT_EQ(r[1].Cr, 0.2);
  EXPECT_EQ(r[1].lr_m, 0.75);
  set_param(c, "obstacles.spheres", "");
  EXPECT_TRUE(c.obstacles.spheres.empty());
  EXPECT_FALSE(c.repulsive());
}

TEST(ObstacleParameters, BadSpheresAreRefusedNamingTheOptionAndTheItem) {
  const std::string o = "obstacles.spheres";
  EXPECT_EQ(refusal(o, "5,0,0,1; 1,2"),
            "--obstacles.spheres: item 2 '1,2' needs 4 or 6 numbers (x,y,z,radius or x,y,z,radius,Cr,lr), got 2");
  EXPECT_EQ(refusal(o, "5,0,0,1,1"),
            "--obstacles.spheres: item 1 '5,0,0,1,1' needs 4 or 6 numbers (x,y,z,radius or x,y,z,radius,Cr,lr), "
            "got 5");
  EXPECT_EQ(refusal(o, "5,0,0,0"), "--obstacles.spheres: item 1: radius must be positive and finite, got 0");
  EXPECT_EQ(refusal(o, "5,0,0,1; 6,0,0,-1"),
            "--obstacles.spheres: item 2: radius must be positive and finite, got -1");
  EXPECT_EQ(refusal(o, "5,0,0,1,-0.5,1"), "--obstacles.spheres: item 1: Cr must be non-negative and finite, got -0.5");
  EXPECT_EQ(refusal(o, "5,0,0,1,0.5,0"), "--obstacles.spheres: item 1: lr must be positive and finite, got 0");
  EXPECT_EQ(refusal(o, "5,0,nan,1"), "--obstacles.spheres: item 1: 'nan' is not a finite number (in '5,0,nan,1')");
  EXPECT_EQ(refusal(o, "5,0,x,1"), "--obstacles.spheres: item 1: expected a number, got 'x' in '5,0,x,1'");
  EXPECT_EQ(refusal(o, "5,0,0,1;;"), "--obstacles.spheres: item 2 is empty in '5,0,0,1;;'");
  EXPECT_EQ(refusal("obstacles.Cr", "-1"), "--obstacles.Cr: must be non-negative and finite, got -1");
  EXPECT_EQ(refusal("obstacles.lr", "0"), "--obstacles.lr: must be positive and finite, got 0");
  EXPECT_EQ(refusal("vehicle.body_radius", "-0.1"), "--vehicle.body_radius: must be non-negative and finite, got -0.1");
  EXPECT_EQ(refusal("sim.trap_speed", "0"), "--sim.trap_speed: must be positive and finite, got 0");
  EXPECT_EQ(refusal("sim.trap_time", "-5"), "--sim.trap_time: must be positive and finite, got -5");
}

// The start, the target and every further target must lie outside every obstacle, the vehicle's
// radius included: the clearance |p - c| - radius - body_radius must be positive.
TEST(ObstacleParameters, AStartOrTargetInsideAnObstacleIsRefusedNamingTheSphereAndThePoint) {
  EXPECT_EQ(refusal({{"obstacles.spheres", "9,9,9,1; 0.5,0,0,0.1"}}), "");  // 0.5 - 0.1 - 0.33 > 0
  EXPECT_EQ(refusal({{"obstacles.spheres", "9,9,9,1; 0.4,0,0,0.1"}}),
            "--obstacles.spheres: item 2 (centre 0.4,0,0, radius 0.1 m) contains the start init.q = 0,0,0: "
            "clearance -0.03 m <= 0 with vehicle.body_radius = 0.33 m");
  EXPECT_EQ(refusal({{"init.q", "-5,0,0"}, {"target.q", "3,0,1"}, {"obstacles.spheres", "3,0,0,0.5"}}),
            "");  // 1 - 0.5 - 0.33 > 0
  EXPECT_EQ(refusal({{"init.q", "-5,0,0"}, {"target.q", "3,0,0.8"}, {"obstacles.spheres", "3,0,0,0.5"}}),
            "--obstacles.spheres: item 1 (centre 3,0,0, radius 0.5 m) contains the target target.q = 3,0,0.8: "
            "clearance -0.03 m <= 0 with vehicle.body_radius = 0.33 m");
  EXPECT_EQ(refusal({{"init.q", "-5,0,0"}, {"target.q", "9,0,0"}, {"target.list", "6,0,0; 3,0.2,0"},
                     {"obstacles.spheres", "3,0,0,0.5"}}),
            "--obstacles.spheres: item 1 (centre 3,0,0, radius 0.5 m) contains target.list point 2 = 3,0.2,0: "
            "clearance -0.63 m <= 0 with vehicle.body_radius = 0.33 m");
  // The vehicle's radius counts: a point sphere of radius 0 would be outside.
  EXPECT_EQ(refusal({{"vehicle.body_radius", "0"}, {"obstacles.spheres", "0.4,0,0,0.1"}}), "");
}

TEST(ObstacleParameters, ForbiddenAttitudesAreRotationVectorsOfAngleAtMostPi) {
  Config c;
  set_param(c, "attitude.forbidden", "0.5,0,0; 0,0,3.14159");
  ASSERT_EQ(c.attitude.forbidden.size(), 2u);
  EXPECT_TRUE(c.repulsive());
  EXPECT_EQ(refusal("attitude.forbidden", "0.5,0,0; 0,3,1"),
            "--attitude.forbidden: item 2: the rotation angle |0,3,1| = 3.1622776601683795 rad exceeds pi");
  EXPECT_EQ(refusal("attitude.forbidden", "0.5,0"),
            "--attitude.forbidden: item 1: expected 3 comma-separated numbers, got '0.5,0'");
  EXPECT_EQ(refusal("attitude.Cr", "-1"), "--attitude.Cr: must be non-negative and finite, got -1");
  EXPECT_EQ(refusal("attitude.lr", "0"), "--attitude.lr: must be positive and finite, got 0");
}

// The distance to level of hover_push.hpp against a search over the yaw of d(Exp(psi e_z), R_k)
// (eq. 3, so3::dist), and the push there against the code's gradient at that level attitude.
TEST(ForbiddenNearLevel, TheDistanceToLevelAndThePushThereAreTheSearchedMinimum) {
  std::mt19937_64 r(5);
  std::uniform_real_distribution<double> u(-1.8, 1.8);
  for (int k = 0; k < 40; ++k) {
    const Vec3 rv(u(r), u(r), u(r));
    if (rv.norm() > 3.1) continue;
    const Mat3 Rk = so3::Exp(rv);
    const auto d_at = [&](double psi) { return so3::dist(so3::Exp(psi * Vec3::UnitZ()), Rk); };
    double best = 0.0;
    for (int i = 0; i < 3600; ++i)
      if (d_at(-so3::kPi + i * so3::kPi / 1800) < d_at(best)) best = -so3::kPi + i * so3::kPi / 1800;
    double lo = best - so3::kPi / 1800, hi = best + so3::kPi / 1800;  // golden section
    for (int i = 0; i < 80; ++i) {
      const double a = hi - 0.618033988749895 * (hi - lo), b = lo + 0.618033988749895 * (hi - lo);
      (d_at(a) < d_at(b) ? hi : lo) = d_at(a) < d_at(b) ? b : a;
    }
    const double psi = 0.5 * (lo + hi);
    EXPECT_NEAR(level_distance_rad(rv), d_at(psi), 1e-7) << rv.transpose();
    const So3VarpParams P = forbidden_attitudes({rv}, 0.7, 0.3);
    const Vec3 g = so3_varp_gradient(P, so3::Exp(psi * Vec3::UnitZ()));
    EXPECT_NEAR(forbidden_push(0.7, 0.3, level_distance_rad(rv)), g.norm(), 1e-6 * g.norm());
  }
}

// Refused when the push at level over C2 exceeds sim.arrive_tol / 2: with the defaults (Cr = 1,
// lr = 0.2, C2 = 0.02, arrive_tol = 0.05) at d = lr ln(sqrt2 Cr / (lr C2 arrive_tol)) = 1.7729 rad,
// a tilt of 1.2536 rad; just above it is accepted. The forbidden-attitude scenario is accepted.
TEST(ForbiddenNearLevel, AForbiddenAttitudeNearLevelIsRefusedWithItsDistanceAndTheThreshold) {
  const Config c;
  const double d_star = 0.2 * std::log(std::sqrt(2.0) * 1.0 / (0.2 * 0.02 * 0.05));
  EXPECT_NEAR(forbidden_level_threshold_rad(c.attitude.Cr, c.attitude.lr, c.gains.C2, c.sim.arrive_tol), d_star, 1e-14);
  const double tilt = d_star / std::sqrt(2.0);
  const auto at = [](double t) { return std::to_string(t) + ",0,0"; };
  EXPECT_EQ(refusal("attitude.forbidden", at(tilt + 1e-4)), "");
  EXPECT_EQ(refusal("attitude.forbidden", "2,0,0; " + at(tilt - 1e-4)).rfind(
                "--attitude.forbidden: item 2 (" + at(tilt - 1e-4).substr(0, 8), 0),
            0u);
  const std::string m = refusal("attitude.forbidden", "0,0.5,0.2");
  EXPECT_EQ(m.rfind("--attitude.forbidden: item 1 (0,0.5,0.2) is too near level: its distance to the nearest level "
                    "attitude is d = ", 0),
            0u)
      << m;
  EXPECT_NE(m.find("below the threshold 1.773 rad"), std::string::npos) << m;
  EXPECT_NE(m.find("more than sim.arrive_tol / 2 = 0.025 m"), std::string::npos) << m;
  // A weaker or shorter-ranged one at the same place is accepted.
  EXPECT_EQ(refusal({{"attitude.forbidden", "0,0.5,0.2"}, {"attitude.lr", "0.05"}}), "");
  EXPECT_EQ(refusal({{"attitude.forbidden", "0,0.5,0.2"}, {"attitude.Cr", "0"}}), "");
  EXPECT_NO_THROW(validate(scenario_config("forbidden-attitude")));
}

}  // namespace obstacle_config_test
}  // namespace varp
