// The obstacle scenarios of the catalog (lib/sim/catalog.cpp, docs/scenarios.md#obstacles): what
// each is documented to show. obstacle-between: the straight segment from start to target crosses
// the sphere (closed form), the flight clears it and arrives, and without repulsion it collides;
// obstacle-slalom and obstacle-gap: the straight path would touch the spheres, the flight keeps a
// positive clearance and arrives; obstacle-trap: the paper's gains stall (trapped); forbidden-
// attitude: the flight keeps a positive distance to the forbidden attitude, larger than without
// its repulsion, and arrives. The paper's catalog is unchanged by them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "varp/model/obstacles.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/summary_json.hpp"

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

TEST(obstacle_catalog, TheFieldScenarioDrawsANewFieldPerSeedWithinItsKeepOuts) {
  // obstacle-field: three random spheres per seed, each at least 1.6 m (clearance) from the
  // target, 1 m from the start and 0.66 m (surface gap) from the others; the keep-out is at
  // least the derived one of its gains, so the target stays the equilibrium within
  // arrive_tol / 2; and another seed gives another field.
  Config c = scenario_config("obstacle-field");
  ASSERT_TRUE(c.obstacles.random_keep_out.has_value());
  Config derived = c;
  derived.obstacles.random_keep_out.reset();
  EXPECT_GE(*c.obstacles.random_keep_out, random_keep_out_m(derived));
  std::vector<Vec3> first_centres;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    c.sim.seed = seed;
    const std::vector<Sphere> o = flight_obstacles(c);
    ASSERT_EQ(o.size(), 3u) << seed;
    for (std::size_t i = 0; i < o.size(); ++i) {
      EXPECT_GE(clearance(o[i], c.vehicle.body_radius, c.target.q), 1.6) << seed;
      EXPECT_GE(clearance(o[i], c.vehicle.body_radius, c.init.q), 1.0) << seed;
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_GE((o[i].c_W - o[j].c_W).norm() - o[i].radius_m - o[j].radius_m, 0.66) << seed;
    }
    if (seed == 1) first_centres = {o[0].c_W, o[1].c_W, o[2].c_W};
    if (seed == 2) EXPECT_NE(o[0].c_W, first_centres[0]);
  }
}

TEST(obstacle_catalog, TheSummaryListsEverySphereTheFlightMetInOrder) {
  // A configured sphere and two random ones: summary.json's "obstacles" has one entry per sphere
  // of flight_obstacles, in its order (the indices min_clearance uses), with the radius written
  // so that it reads back exactly.
  Config c = scenario_config("obstacle-field");
  c.obstacles.spheres = {SphereSpec{Vec3(3.0, -2.5, 0.0), 0.25, {}, {}}};
  c.obstacles.random_count = 2;
  c.sim.tf = 1.0;
  validate(c);
  const std::vector<Sphere> o = flight_obstacles(c);
  ASSERT_EQ(o.size(), 3u);
  const std::string j = summary_json(c, run_flight(c));
  std::size_t at = j.find("\"obstacles\": [");
  ASSERT_NE(at, std::string::npos) << j;
  for (const Sphere& s : o) {
    at = j.find("\"centre\": [", at);
    ASSERT_NE(at, std::string::npos);
    std::size_t p = at + 11;
    for (int k = 0; k < 3; ++k) {  // "x, y, z" written so that each reads back exactly
      std::size_t used = 0;
      EXPECT_EQ(std::stod(j.substr(p, 40), &used), s.c_W[k]);
      p = j.find_first_not_of(", \n", p + used);
    }
    at = j.find("\"radius\": ", at);
    ASSERT_NE(at, std::string::npos);
    at += 10;
    EXPECT_EQ(std::stod(j.substr(at, 30)), s.radius_m);
  }
  EXPECT_EQ(j.find("\"radius\": ", at), std::string::npos);  // no fourth
  c.obstacles.spheres.clear();
  c.obstacles.random_count = 0;
  EXPECT_EQ(summary_json(c, run_flight(c)).find("\"obstacles\""), std::string::npos);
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
