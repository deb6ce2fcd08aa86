// The obstacle scenarios of the catalog (lib/sim/catalog.cpp, docs/scenarios.md#obstacles): what
// each is documented to show. obstacle-between: the straight segment from start to target crosses
// the sphere (closed form), the flight clears it and arrives, and without repulsion it collides;
// obstacle-slalom and obstacle-gap: the straight path would touch the spheres, the flight keeps a
// positive clearance and arrives; obstacle-trap: the paper's gains stall (trapped); forbidden-
// attitude: the flight keeps a positive distance to the forbidden attitude, larger than without
// its repulsion, and arrives. The paper's catalog is unchanged by them.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "varp/model/obstacles.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"

namespace varp {
namespace {

/// The distance from c to the segment a-b (closed form: the projection clamped to the segment).
double segment_distance(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 d = b - a;
  const double u = std::clamp((c - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + u * d - c).norm();
}

/// The smallest clearance of the body along the straight segment from start to target.
double straight_clearance(const Config& c) {
  double m = 1e300;
  for (const auto& s : c.obstacles.resolved())
    m = std::min(m, segment_distance(c.init.q, c.target.q, s.c_W) - s.radius_m - c.vehicle.body_radius);
  return m;
}

TEST(obstacle_catalog, BetweenStraightSegmentCrossesTheSphere) {
  const Config c = scenario_config("obstacle-between");
  ASSERT_EQ(c.obstacles.spheres.size(), 1u);
  const SphereSpec& s = c.obstacles.spheres[0];
  EXPECT_LT(segment_distance(c.init.q, c.target.q, s.c_W), s.radius_m);  // the sphere itself, not only the body
}

TEST(obstacle_catalog, BetweenClearsTheSphereAndArrives) {
  const Summary s = run_flight(scenario_config("obstacle-between"));
  EXPECT_TRUE(s.met_target()) << to_string(s.status) << ": " << s.reason;
  ASSERT_TRUE(s.min_clearance.has_value());
  EXPECT_GT(s.min_clearance->m, 0.05);
}

TEST(obstacle_catalog, BetweenWithoutRepulsionCollides) {
  Config c = scenario_config("obstacle-between");
  c.obstacles.Cr = 0.0;
  const Summary s = run_flight(c);
  EXPECT_EQ(s.status, FlightStatus::collision) << s.reason;
  ASSERT_TRUE(s.min_clearance.has_value());
  EXPECT_LE(s.min_clearance->m, 0.0);
}

TEST(obstacle_catalog, SlalomAndGapKeepAPositiveClearanceWhereTheStraightPathTouches) {
  for (const char* name : {"obstacle-slalom", "obstacle-gap"}) {
    const Config c = scenario_config(name);
    if (std::string(name) == "obstacle-slalom") {
      EXPECT_GE(c.obstacles.spheres.size(), 3u);
      EXPECT_LT(straight_clearance(c), 0.0) << name;  // flying straight would hit
    } else {
      EXPECT_GT(straight_clearance(c), 0.0) << name;  // the gap is wide enough for the body
      // ... and closed everywhere else along the wall: a start 1.4 m aside flies into it.
      Config aside = c;
      aside.init.q.y() = 1.4;
      aside.target.q.y() = 1.4;
      EXPECT_LT(straight_clearance(aside), 0.0);
    }
    const Summary s = run_flight(c);
    EXPECT_TRUE(s.met_target()) << name << ": " << to_string(s.status) << ": " << s.reason;
    ASSERT_TRUE(s.min_clearance.has_value()) << name;
    EXPECT_GT(s.min_clearance->m, 0.0) << name;
  }
}

TEST(obstacle_catalog, TrapStallsWithThePapersGains) {
  const Summary s = run_flight(scenario_config("obstacle-trap"));
  EXPECT_EQ(s.status, FlightStatus::trapped) << s.reason;
  EXPECT_GT(s.final_distance, 3.0);  // in front of the cup, far from the target
  ASSERT_TRUE(s.min_clearance.has_value());
  EXPECT_GT(s.min_clearance->m, 0.0);
}

TEST(obstacle_catalog, ForbiddenAttitudeKeepsItsDistanceAndArrives) {
  const Config c = scenario_config("forbidden-attitude");
  const Summary s = run_flight(c);
  EXPECT_TRUE(s.met_target()) << to_string(s.status) << ": " << s.reason;
  ASSERT_TRUE(s.min_forbidden_distance.has_value());
  EXPECT_GT(s.min_forbidden_distance->rad, 0.0);
  // Without its repulsion the manoeuvre passes (almost) through it: the field at least doubles
  // the closest distance.
  Config free = c;
  free.attitude.Cr = 0.0;
  const Summary f = run_flight(free);
  ASSERT_TRUE(f.min_forbidden_distance.has_value());
  EXPECT_GT(s.min_forbidden_distance->rad, 2.0 * f.min_forbidden_distance->rad);
}

TEST(obstacle_catalog, ThePapersCatalogIsUnchangedAndTheObstacleScenariosApply) {
  EXPECT_EQ(scenario_catalog().size(), 15u);
  const auto names = scenario_names();
  for (const auto& o : obstacle_catalog()) {
    EXPECT_EQ(std::find(names.begin(), names.end(), o.name), names.end()) << o.name;
    const Config c = scenario_config(o.name);
    EXPECT_EQ(c.scenario, o.name);
    EXPECT_TRUE(c.repulsive()) << o.name;
    EXPECT_NO_THROW(validate(c)) << o.name;
  }
}

}  // namespace
}  // namespace varp
