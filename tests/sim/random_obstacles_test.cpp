// Random obstacle fields (obstacles.random_*, docs/obstacles.md): the geometry of the draw, the
// redraw that keeps the start and the targets outside, the refusals, and one set of obstacles for
// the law and for the metrics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "varp/control/repulsive_field.hpp"
#include "varp/model/random.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/sim/law_factories.hpp"
#include "varp/sim/parameters.hpp"

namespace varp {
namespace random_obstacles_test {

/// A spec of `count` spheres along the segment (0,0,0) -> (4,0,0), with no keep-out point.
RandomObstacleSpec segment_spec(int count, double spread) {
  RandomObstacleSpec s;
  s.count = count;
  s.a_W = Vec3(0.0, 0.0, 0.0);
  s.b_W = Vec3(4.0, 0.0, 0.0);
  s.radius_min_m = 0.2;
  s.radius_max_m = 0.5;
  s.spread_m = spread;
  s.Cr = 0.1;
  s.lr_m = 0.5;
  s.body_radius_m = 0.33;
  return s;
}

std::string random_field_refusal(const std::vector<std::pair<std::string, std::string>>& settings) {
  Config c;
  try {
    for (const auto& [name, value] : settings) set_param(c, name, value);
    validate(c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RandomObstacles, CentresLieWithinTheMiddleOfTheSegmentAndTheSpreadAndRadiiWithinTheirInterval) {
  // Along a tilted segment: the fraction of the projection in [0.2, 0.8], the distance from the
  // line at most the spread, the radius in [min, max], and the extremes approached (n large).
  RandomObstacleSpec s = segment_spec(4000, 0.7);
  s.a_W = Vec3(1.0, -2.0, 0.5);
  s.b_W = Vec3(-1.0, 3.0, 2.5);
  const RandomObstacles r = draw_random_obstacles(s, 42);
  ASSERT_FALSE(r.failed);
  ASSERT_EQ(r.spheres.size(), 4000u);
  const Vec3 d = s.b_W - s.a_W;
  double u_lo = 1.0, u_hi = 0.0, off_hi = 0.0, r_lo = 1.0, r_hi = 0.0;
  for (const Sphere& o : r.spheres) {
    const double u = (o.c_W - s.a_W).dot(d) / d.squaredNorm();
    const double off = (o.c_W - s.a_W - u * d).norm();
    u_lo = std::min(u_lo, u);
    u_hi = std::max(u_hi, u);
    off_hi = std::max(off_hi, off);
    r_lo = std::min(r_lo, o.radius_m);
    r_hi = std::max(r_hi, o.radius_m);
    EXPECT_EQ(o.Cr, 0.1);
    EXPECT_EQ(o.lr_m, 0.5);
  }
  EXPECT_GE(u_lo, 0.2 - 1e-12);
  EXPECT_LE(u_hi, 0.8 + 1e-12);
  EXPECT_LT(u_lo, 0.21);
  EXPECT_GT(u_hi, 0.79);
  EXPECT_LE(off_hi, 0.7 + 1e-12);
  EXPECT_GT(off_hi, 0.69);
  EXPECT_GE(r_lo, 0.2);
  EXPECT_LE(r_hi, 0.5);
}

TEST(RandomObstacles, OffsetsAreUniformOnTheDiscOfTheSpread) {
  // Area-uniform: P(|offset| < spread / sqrt 2) = 1/2, and the offset has no preferred direction
  // in the perpendicular plane (its mean is 0). 4000 draws: the standard error of the fraction is
  // 0.008; of each mean component spread / (2 sqrt n) = 0.008 spread.
  const RandomObstacleSpec s = segment_spec(4000, 1.0);
  const RandomObstacles r = draw_random_obstacles(s, 7);
  ASSERT_FALSE(r.failed);
  double inner = 0.0;
  Vec3 mean = Vec3::Zero();
  for (const Sphere& o : r.spheres) {
    const Vec3 off(0.0, o.c_W.y(), o.c_W.z());  // the segment is the x axis
    inner += off.norm() < 1.0 / std::sqrt(2.0);
    mean += off / 4000.0;
  }
  EXPECT_NEAR(inner / 4000.0, 0.5, 0.03);
  EXPECT_NEAR(mean.y(), 0.0, 0.04);
  EXPECT_NEAR(mean.z(), 0.0, 0.04);
}

TEST(RandomObstacles, ADrawThatWouldContainAKeepOutPointIsRedrawn) {
  // A keep-out point on the segment's middle: without the redraw about half the spheres of this
  // spec would contain it; with it every sphere leaves it a positive clearance.
  RandomObstacleSpec s = segment_spec(200, 0.3);
  s.keep_out_W = {Vec3(2.0, 0.0, 0.0)};
  const RandomObstacles r = draw_random_obstacles(s, 3);
  ASSERT_FALSE(r.failed);
  ASSERT_EQ(r.spheres.size(), 200u);
  for (const Sphere& o : r.spheres) EXPECT_GT(clearance(o, s.body_radius_m, s.keep_out_W[0]), 0.0);
  RandomObstacleSpec free = s;
  free.keep_out_W.clear();
  int containing = 0;
  for (const Sphere& o : draw_random_obstacles(free, 3).spheres)
    containing += !(clearance(o, s.body_radius_m, s.keep_out_W[0]) > 0.0);
  EXPECT_GT(containing, 20);
}

TEST(RandomObstacles, ASphereWithNoPlaceIsReportedAfterTheBoundedAttempts) {
  // Every centre on the segment, x in [0.8, 3.2], every radius 1.5 m: the middle point (2, 0, 0)
  // is always inside (|c - p| <= 1.2 < 1.5 + 0.33), so the first sphere never finds a place.
  RandomObstacleSpec s = segment_spec(3, 0.0);
  s.radius_min_m = s.radius_max_m = 1.5;
  s.keep_out_W = {Vec3(2.0, 0.0, 0.0)};
  const RandomObstacles r = draw_random_obstacles(s, 1);
  ASSERT_TRUE(r.failed.has_value());
  EXPECT_EQ(*r.failed, 0);
  EXPECT_TRUE(r.spheres.empty());
}

TEST(RandomObstacles, EverySphereLeavesTheTargetsAtLeastTheKeepOut) {
  // Targets at both ends and one in the middle of the segment; a keep-out of 0.6 m. Without it
  // many spheres of this spec come nearer; with it none does, and some come close to the bound.
  RandomObstacleSpec s = segment_spec(300, 0.8);
  s.targets_W = {Vec3(4.0, 0.0, 0.0), Vec3(2.0, 0.0, 0.0)};
  s.target_keep_out_m = 0.6;
  const RandomObstacles r = draw_random_obstacles(s, 5);
  ASSERT_FALSE(r.failed);
  ASSERT_EQ(r.spheres.size(), 300u);
  double nearest = 1e9;
  for (const Sphere& o : r.spheres)
    for (const Vec3& p : s.targets_W) nearest = std::min(nearest, clearance(o, s.body_radius_m, p));
  EXPECT_GE(nearest, 0.6);
  EXPECT_LT(nearest, 0.65);
  RandomObstacleSpec free = s;
  free.target_keep_out_m = 0.0;
  int nearer = 0;
  for (const Sphere& o : draw_random_obstacles(free, 5).spheres)
    nearer += clearance(o, s.body_radius_m, s.targets_W[1]) < 0.6;
  EXPECT_GT(nearer, 30);
}

/// Over the draws of seeds 1..40: the smallest clearance of the start and the smallest gap
/// between the surfaces of two spheres of one draw.
std::pair<double, double> nearest_start_and_pair(const RandomObstacleSpec& s) {
  double start = 1e9, pair = 1e9;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const RandomObstacles r = draw_random_obstacles(s, seed);
    EXPECT_FALSE(r.failed) << seed;
    for (std::size_t i = 0; i < r.spheres.size(); ++i) {
      const Sphere& a = r.spheres[i];
      start = std::min(start, clearance(a, s.body_radius_m, s.a_W));
      for (std::size_t j = 0; j < i; ++j)
        pair = std::min(pair, (a.c_W - r.spheres[j].c_W).norm() - a.radius_m - r.spheres[j].radius_m);
    }
  }
  return {start, pair};
}

TEST(RandomObstacles, EverySphereLeavesTheStartItsKeepOutAndTheSpheresBeforeItTheirSeparation) {
  // A start keep-out of 0.5 m and a gap of 0.3 m between the surfaces of any two spheres: both
  // hold for every sphere and pair, both bounds are approached, and without them the draw breaks
  // each.
  RandomObstacleSpec s = segment_spec(8, 1.0);
  s.keep_out_W = {s.a_W};
  s.start_keep_out_m = 0.5;
  s.separation_m = 0.3;
  const auto [start, pair] = nearest_start_and_pair(s);
  EXPECT_GE(start, 0.5);
  EXPECT_LT(start, 0.55);
  EXPECT_GE(pair, 0.3);
  EXPECT_LT(pair, 0.35);
  RandomObstacleSpec free = s;
  free.start_keep_out_m = free.separation_m = 0.0;
  const auto [free_start, free_pair] = nearest_start_and_pair(free);
  EXPECT_LT(free_start, 0.5);
  EXPECT_LT(free_pair, 0.0);  // 8 spheres in this tube overlap somewhere
}

/// The equilibrium of the steering field f = C2 G eps + push (steering_field, the law's) on the
/// ray from the target away from the spheres: the distance d in (0, 1) m where f . e = 0, by
/// bisection (f . e > 0 at the target, where only the push acts, < 0 at 1 m, where the attraction
/// C2 |eps| dominates).
double equilibrium_offset(const Gains& g, const std::vector<Sphere>& spheres, double body_radius_m,
                          const Vec3& target_W, const Vec3& e) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    const Vec3 f = steering_field(g, spheres, body_radius_m, target_W + mid * e, target_W);
    (f.dot(e) > 0.0 ? lo : hi) = mid;  // still pushed outwards: the equilibrium is farther
  }
  return 0.5 * (lo + hi);
}

TEST(RandomObstacles, TheDerivedKeepOutMovesTheTargetEquilibriumByAtMostHalfTheArrivalTolerance) {
  // The worst layout the keep-out allows: N spheres all on the segment just before the target,
  // each exactly random_keep_out_m from it, so their pushes add up along the approach. The
  // equilibrium of the law's own field then lies at most arrive_tol / 2 beyond the target, and
  // not far inside that bound (the push decays as the vehicle moves out: exp(-d / lr)).
  for (const auto& [count, Cr, lr] : {std::tuple{3, 0.4, 0.2}, std::tuple{1, 1.0, 0.3}, std::tuple{10, 0.2, 0.5}}) {
    Config c;
    set_param(c, "target.q", "4,0,0");
    c.obstacles.random_count = count;
    c.obstacles.Cr = Cr;
    c.obstacles.lr = lr;
    const double k = random_keep_out_m(c);
    ASSERT_GT(k, 0.0);
    const Vec3 e(1.0, 0.0, 0.0);  // from the start through the target
    std::vector<Sphere> spheres;
    for (int j = 0; j < count; ++j)  // radius 0.3 m; centres on the ray from the target towards the start
      spheres.push_back(Sphere{c.target.q - (k + c.vehicle.body_radius + 0.3) * e, 0.3, Cr, lr});
    const double d = equilibrium_offset(c.gains, spheres, c.vehicle.body_radius, c.target.q, e);
    EXPECT_LE(d, c.sim.arrive_tol / 2.0) << count << " spheres, Cr " << Cr << ", lr " << lr;
    EXPECT_GE(d, 0.35 * c.sim.arrive_tol) << count << " spheres, Cr " << Cr << ", lr " << lr;
  }
  // Weak spheres need no keep-out; a configured value replaces the derived one.
  Config weak;
  weak.obstacles.random_count = 1;
  weak.obstacles.Cr = 1e-4;
  EXPECT_EQ(random_keep_out_m(weak), 0.0);
  weak.obstacles.random_keep_out = 0.25;
  EXPECT_EQ(random_keep_out_m(weak), 0.25);
}

TEST(RandomObstacleParameters, BadRandomFieldsAreRefusedNamingTheOption) {
  const std::vector<std::pair<std::string, std::string>> path{{"target.q", "4,0,0"}};
  auto with = [&](std::vector<std::pair<std::string, std::string>> more) {
    auto all = path;
    all.insert(all.end(), more.begin(), more.end());
    return random_field_refusal(all);
  };
  EXPECT_EQ(with({{"obstacles.random_count", "2"}}), "");
  EXPECT_EQ(with({{"obstacles.random_count", "-1"}}).rfind("--obstacles.random_count:", 0), 0u);
  EXPECT_EQ(with({{"obstacles.random_count", "1001"}}),
            "--obstacles.random_count: must be an integer from 0 to 1000, got 1001");
  EXPECT_EQ(with({{"obstacles.random_radius_min", "0"}}).rfind("--obstacles.random_radius_min:", 0), 0u);
  EXPECT_EQ(with({{"obstacles.random_spread", "-0.5"}}).rfind("--obstacles.random_spread:", 0), 0u);
  EXPECT_EQ(with({{"obstacles.random_keep_out", "-0.1"}}).rfind("--obstacles.random_keep_out:", 0), 0u);
  EXPECT_EQ(with({{"obstacles.random_start_keep_out", "-0.1"}}).rfind("--obstacles.random_start_keep_out:", 0), 0u);
  EXPECT_EQ(with({{"obstacles.random_separation", "-0.1"}}).rfind("--obstacles.random_separation:", 0), 0u);
  EXPECT_EQ(with({{"obstacles.random_count", "1"}, {"obstacles.random_radius_max", "0.1"}}),
            "--obstacles.random_radius_max: must be finite and at least obstacles.random_radius_min = 0.2, got 0.1");
  // Checked with or without random spheres (as disturbance.random_t_max).
  EXPECT_EQ(with({{"obstacles.random_radius_max", "0.1"}}).rfind("--obstacles.random_radius_max:", 0), 0u);
  // No segment (the start is the target, as in the bare defaults a study's base starts from): no
  // random sphere and no refusal.
  EXPECT_EQ(random_field_refusal({{"obstacles.random_count", "1"}}), "");
  Config at_target;
  at_target.obstacles.random_count = 1;
  EXPECT_TRUE(flight_obstacles(at_target).empty());
  // A segment too short for spheres of at least 3 m that must leave both ends outside.
  const std::string why = with({{"target.q", "1,0,0"},
                                {"obstacles.random_count", "2"},
                                {"obstacles.random_radius_min", "3"},
                                {"obstacles.random_radius_max", "3"},
                                {"obstacles.random_spread", "0"}});
  EXPECT_EQ(why.rfind("--obstacles.random_count: random sphere 1 of 2 found no place in 1000 draws", 0), 0u) << why;
}

TEST(RandomObstacleFields, FollowTheConfiguredSpheresAndAreAFunctionOfTheFlightSeed) {
  Config c;
  set_param(c, "target.q", "4,0,0");
  set_param(c, "obstacles.spheres", "2,3,0,0.5");
  set_param(c, "obstacles.random_count", "3");
  validate(c);
  const std::vector<Sphere> a = flight_obstacles(c);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[0].c_W, Vec3(2, 3, 0));  // the configured one first
  EXPECT_EQ(a[0].radius_m, 0.5);
  const std::vector<Sphere> again = flight_obstacles(c);
  for (std::size_t j = 0; j < a.size(); ++j) EXPECT_EQ(again[j].c_W, a[j].c_W);
  c.sim.seed = 2;  // another flight: another field
  const std::vector<Sphere> b = flight_obstacles(c);
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[0].c_W, a[0].c_W);
  EXPECT_NE(b[1].c_W, a[1].c_W);
  // Independent of the other random streams: random impulses do not move the spheres.
  Config d = c;
  set_param(d, "disturbance.random_count", "2");
  const std::vector<Sphere> e = flight_obstacles(d);
  for (std::size_t j = 0; j < b.size(); ++j) EXPECT_EQ(e[j].c_W, b[j].c_W);
}

TEST(RandomObstacleFields, TheLawIsRepelledByTheObstaclesTheMetricsMeasure) {
  Config c;
  set_param(c, "target.q", "4,0,0");
  set_param(c, "obstacles.random_count", "2");
  set_param(c, "sim.seed", "11");
  validate(c);
  const RepulsiveField field = repulsive_field(c);
  const std::vector<Sphere> obstacles = flight_obstacles(c);
  ASSERT_EQ(field.spheres.size(), 2u);
  for (std::size_t j = 0; j < obstacles.size(); ++j) {
    EXPECT_EQ(field.spheres[j].c_W, obstacles[j].c_W);
    EXPECT_EQ(field.spheres[j].radius_m, obstacles[j].radius_m);
  }
  // The flight's min_clearance is measured against the same spheres: it is at most the clearance
  // of the start, computed here from flight_obstacles.
  c.sim.tf = 0.5;
  const Summary s = run_flight(c);
  ASSERT_TRUE(s.min_clearance.has_value());
  EXPECT_LE(s.min_clearance->m, min_clearance(obstacles, c.vehicle.body_radius, c.init.q).m);
  EXPECT_GE(s.min_clearance->obstacle, 0);
  EXPECT_LT(s.min_clearance->obstacle, 2);
}

}  // namespace random_obstacles_test
}  // namespace varp
