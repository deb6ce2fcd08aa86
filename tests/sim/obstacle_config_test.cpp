// The obstacle and forbidden-attitude parameters (docs/obstacles.md): their formats, the canonical
// text, and every bad input refused with the option and the item named.
#include <gtest/gtest.h>

#include <string>
#include <vector>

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

}  // namespace obstacle_config_test
}  // namespace varp
