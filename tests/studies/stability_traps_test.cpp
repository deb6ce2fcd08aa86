// The trap map of the stability study (studies/stability/stability_traps.cpp) through its C++ API:
// the outcomes of known cells of the obstacle-trap layout (a start in front of the cup stalls, a
// start 2 m off to the side goes round it, a start inside a sphere is not flown, and without
// repulsion the straight path collides), the grid's and the yaws' points, the rows' exact round trip, the
// option checks.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/sim/linearize.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/stability/stability.hpp"

namespace varp {
namespace {

using namespace varp::studies;

StabilityOptions traps_only(int grid, double span, int yaws) {
  StabilityOptions o;
  o.analyses = {StabilityAnalysis::traps};
  o.trap_grid = grid;
  o.trap_span = span;
  o.trap_yaws = yaws;
  return o;
}

const TrapRow& cell(const TrapResult& r, double x, double y) {
  for (const auto& row : r.grid)
    if (row.q0.x() == x && row.q0.y() == y) return row;
  throw std::runtime_error("no cell at (" + std::to_string(x) + ", " + std::to_string(y) + ")");
}

TEST(trap_map, KnownCellsOfTheCupLayout) {
  const Config base = scenario_config("obstacle-trap");
  engine::Context ctx(1);
  // Starts x, y in {-2, 0, 2} (a 4 m square centred on the scenario's start, the origin).
  const TrapResult r = traps_analysis(traps_only(3, 4.0, 1), base, ctx);
  ASSERT_EQ(r.grid.size(), 9u);
  ASSERT_EQ(r.yaw.size(), 1u);
  EXPECT_EQ(cell(r, 0.0, 0.0).outcome, TrapOutcome::trapped);  // head-on, in front of the cup
  EXPECT_EQ(cell(r, 0.0, 2.0).outcome, TrapOutcome::reached);  // off to the side: round the cup
  EXPECT_EQ(cell(r, 0.0, -2.0).outcome, TrapOutcome::reached);
  std::size_t total = 0;
  for (const auto n : r.grid_counts) total += n;
  EXPECT_EQ(total, r.grid.size());
  // The yaw map's one yaw, -180 deg, at the scenario's start.
  EXPECT_EQ(r.yaw[0].yaw_deg, -180.0);
  EXPECT_EQ(r.yaw[0].q0, base.init.q);
  // A start at the centre of the sphere on the path (3.3, 0, 0), radius 0.35: not flown, on
  // either map, with its clearance in closed form.
  Config at_centre = base;
  at_centre.init.q = Vec3(3.3, 0.0, 0.0);
  const TrapResult in = traps_analysis(traps_only(1, 1.0, 1), at_centre, ctx);
  for (const TrapRow* row : {&in.grid[0], &in.yaw[0]}) {
    EXPECT_EQ(row->outcome, TrapOutcome::inside);
    EXPECT_NEAR(row->start_clearance, -0.35 - base.vehicle.body_radius, 1e-12);
  }
  EXPECT_EQ(in.grid_counts[static_cast<std::size_t>(TrapOutcome::inside)], 1u);
}

TEST(trap_map, WithoutRepulsionTheStraightPathCollides) {
  Config base = scenario_config("obstacle-trap");
  base.obstacles.Cr = 0.0;
  engine::Context ctx(1);
  const TrapResult r = traps_analysis(traps_only(1, 1.0, 1), base, ctx);
  ASSERT_EQ(r.grid.size(), 1u);
  EXPECT_EQ(r.grid[0].q0, base.init.q);
  EXPECT_EQ(r.grid[0].outcome, TrapOutcome::collision);
  EXPECT_EQ(r.grid[0].status, FlightStatus::collision);
  ASSERT_TRUE(r.grid[0].min_clearance.has_value());
  EXPECT_LE(*r.grid[0].min_clearance, 0.0);
}

TEST(trap_map, GridAndYawPoints) {
  const StabilityOptions o = traps_only(5, 2.0, 4);
  EXPECT_EQ(trap_axis(o, 1.0), (std::vector<double>{0.0, 0.5, 1.0, 1.5, 2.0}));
  EXPECT_EQ(trap_yaws(o), (std::vector<double>{-180.0, -90.0, 0.0, 90.0}));
  EXPECT_EQ(trap_axis(traps_only(1, 2.0, 1), -0.3), std::vector<double>{-0.3});
  // trap_config: the start moved, yaw composed about the world z axis, init.random off.
  Config base = scenario_config("obstacle-trap");
  base.init.random = true;
  const Config c = trap_config(base, Vec3(1.0, 2.0, 0.0), 90.0);
  EXPECT_FALSE(c.init.random);
  EXPECT_EQ(c.init.q, Vec3(1.0, 2.0, 0.0));
  EXPECT_NEAR((c.init.rotvec - Vec3(0.0, 0.0, M_PI / 2)).norm(), 0.0, 1e-15);
}

TEST(trap_map, RowsRoundTripExactly) {
  TrapRow a;
  a.q0 = Vec3(0.1, -1.0 / 3.0, 2.0);
  a.yaw_deg = -150.0;
  a.start_clearance = 0.1 + 1e-17;
  a.outcome = TrapOutcome::trapped;
  a.status = FlightStatus::trapped;
  a.final_distance = 3.25;
  a.t_end = 61.23;
  a.min_clearance = 1.0 / 7.0;
  EXPECT_EQ(TrapRow::from_text(a.to_text()), a);
  TrapRow in;  // a start inside an obstacle: no flight fields
  in.outcome = TrapOutcome::inside;
  in.start_clearance = -0.2;
  EXPECT_EQ(TrapRow::from_text(in.to_text()), in);
  TrapRow none;  // no obstacles (forbidden attitudes only): the clearance is +inf, written empty
  none.start_clearance = std::numeric_limits<double>::infinity();
  none.outcome = TrapOutcome::reached;
  none.time_to_target = 12.5;
  EXPECT_EQ(TrapRow::from_text(none.to_text()), none);
  EXPECT_EQ(trap_header().substr(0, 6), "x,y,z,");
}

/// What validate_stability(o, c) refuses with ("" when it accepts).
std::string error_of(const StabilityOptions& o, const Config& c) {
  try {
    validate_stability(o, c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(trap_map, OptionChecksNameTheOption) {
  const Config base = scenario_config("obstacle-trap");
  EXPECT_EQ(error_of(traps_only(0, 4.0, 1), base).rfind("--trap-grid: must be in [1, 201]", 0), 0u);
  EXPECT_EQ(error_of(traps_only(3, 0.0, 1), base).rfind("--trap-span: must be positive", 0), 0u);
  EXPECT_EQ(error_of(traps_only(3, 4.0, 0), base).rfind("--trap-yaws: must be in [1, 360]", 0), 0u);
  EXPECT_EQ(error_of(traps_only(3, 4.0, 1), scenario_config("horizontal")).rfind("--analyses: traps needs obstacles", 0),
            0u);
  EXPECT_EQ(error_of(traps_only(3, 4.0, 1), base), "");
  // Forbidden attitudes alone (no sphere, configured or random): no start can be trapped.
  Config attitudes_only = scenario_config("horizontal");
  set_param(attitudes_only, "attitude.forbidden", "2,0,0");
  validate(attitudes_only);
  EXPECT_EQ(error_of(traps_only(3, 4.0, 1), attitudes_only).rfind("--obstacles.spheres: the trap map (--analyses traps) needs spheres", 0),
            0u)
      << error_of(traps_only(3, 4.0, 1), attitudes_only);
}

StabilityOptions only(StabilityAnalysis a) {
  StabilityOptions o;
  o.analyses = {a};
  return o;
}

/// horizontal (target 4,0,0) with one sphere on the x axis beyond the target, placed so that its
/// push at the target is |f_rep| / C2 = Cr exp(-s / lr) / C2 = push_m: s = lr ln(Cr / (C2 push_m)).
Config sphere_pushing_target(double push_m) {
  Config c = scenario_config("horizontal");
  const double r = 0.3, Cr = c.obstacles.Cr, lr = c.obstacles.lr;
  const double s = lr * std::log(Cr / (c.gains.C2 * push_m));
  const double x = c.target.q.x() + s + r + c.vehicle.body_radius;
  set_param(c, "obstacles.spheres", "-3,5,0,0.2; " + std::to_string(x) + ",0,0," + std::to_string(r));
  validate(c);
  return c;
}

// The analyses that linearise at hover refuse a push at the target above sim.arrive_tol / 2 (in
// equivalent metres, 2.5 cm by default), naming the sphere's item; the trap map flies and does not.
TEST(trap_map, TheHoverAnalysesRefuseASpherePushingAtTheTarget) {
  const Config near = sphere_pushing_target(0.03), far = sphere_pushing_target(0.02);
  for (const StabilityAnalysis a :
       {StabilityAnalysis::hover, StabilityAnalysis::drag, StabilityAnalysis::dt, StabilityAnalysis::rate}) {
    const std::string m = error_of(only(a), near);
    EXPECT_EQ(m.rfind("--obstacles.spheres: item 2 (centre ", 0), 0u) << m;
    EXPECT_NE(m.find("|f_rep| / gains.C2 = 0.03 m exceeds sim.arrive_tol / 2 = 0.025 m"), std::string::npos) << m;
    EXPECT_EQ(error_of(only(a), far), "") << to_string(a);
  }
  EXPECT_EQ(error_of(traps_only(1, 1.0, 1), near), "");
  // Random spheres are named by their option. With the derived keep-out (obstacles.random_keep_out
  // empty) they cannot push that hard at the target; with the keep-out off they do.
  Config random = scenario_config("horizontal");
  set_param(random, "obstacles.random_count", "3");
  set_param(random, "obstacles.random_spread", "0.3");
  validate(random);
  EXPECT_EQ(error_of(only(StabilityAnalysis::hover), random), "");
  set_param(random, "obstacles.random_keep_out", "0");
  validate(random);
  EXPECT_EQ(error_of(only(StabilityAnalysis::hover), random).rfind("--obstacles.random_count: random sphere ", 0), 0u)
      << error_of(only(StabilityAnalysis::hover), random);
  // A sphere far from the target (s / lr = 100) leaves the linearisation as without it, to round-off.
  Config remote = scenario_config("horizontal");
  set_param(remote, "obstacles.spheres", "4,30.63,0,0.3");
  ASSERT_EQ(error_of(only(StabilityAnalysis::hover), remote), "");
  const Eigen::MatrixXd A = hover_jacobian(remote), A0 = hover_jacobian(scenario_config("horizontal"));
  EXPECT_LT((A - A0).lpNorm<Eigen::Infinity>(), 1e-12);
}

// With a target list the hover point is the final target, but the spheres are the flight's: drawn
// along init.q -> target.q, not along the segment to the final target.
TEST(trap_map, TheHoverPointKeepsTheRandomSpheresOfTheFlight) {
  Config c = scenario_config("horizontal");
  set_param(c, "obstacles.random_count", "2");
  set_param(c, "obstacles.random_keep_out", "0");
  set_param(c, "target.list", "0,4,0");
  validate(c);
  const std::vector<Sphere> flight = flight_obstacles(c), hover = flight_obstacles(hover_config(c));
  ASSERT_EQ(hover.size(), flight.size());
  for (std::size_t j = 0; j < flight.size(); ++j) {
    EXPECT_EQ(hover[j].c_W, flight[j].c_W);
    EXPECT_EQ(hover[j].radius_m, flight[j].radius_m);
  }
  EXPECT_EQ(hover_config(c).target.q, Vec3(0, 4, 0));
}

}  // namespace
}  // namespace varp
