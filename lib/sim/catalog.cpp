#include "varp/sim/catalog.hpp"

#include <functional>
#include <utility>

namespace varp {

// Catalog coordinates and gains (the paper's were lost with its figures, docs/paper-gaps.md). Every flight
// starts at the origin; z is up. Distances are a few metres, as the paper's panels suggest
// (trajectory discrepancies "of the order of millimeters", speeds near hover). Final times are
// long enough for every flight to settle within sim.arrive_tol with the default gains (the test
// catalog_test.cpp checks it). Gain set 1 is Gains{} (the defaults, docs/paper-gaps.md); set 2 doubles
// the positional steering C2 (Section 3.9: "wider trajectory"; the paper also says "considerably
// lesser time", which this law does not show here: see docs/paper-gaps.md).
namespace {

Gains gain_set_2() {
  Gains g;
  g.C2 = 0.04;  // twice set 1's steering: larger tilt, wider path
  return g;
}

const std::vector<Vec3>& shift_points() {
  // Four successive targets after the first, a closed tour in 3D (m).
  static const std::vector<Vec3> pts{Vec3(3.0, 3.0, 1.0), Vec3(0.0, 4.0, 2.0), Vec3(-2.0, 1.0, 0.5)};
  return pts;
}

struct Entry {
  Scenario info;
  std::function<void(Config&)> apply;
};

void base(Config& c, Vec3 target, double tf) {
  c.target.q = target;
  c.sim.tf = tf;
}

// Seeds of the four random-initial-condition scenarios: each gives an initial tilt of 15-20 deg,
// the upper part of the distribution (docs/paper-gaps.md); every one of seeds
// 1-12 reaches the target, so the choice shows the harder cases, not the lucky ones.
void random_ic(Config& c, std::uint64_t seed) {
  c.init.random = true;
  c.sim.seed = seed;
}

const std::vector<Entry>& entries() {
  static const std::vector<Entry> e{
      {{"above", "Fig. 2", "target above the start, favourable initial conditions"},
       [](Config& c) { base(c, Vec3(2.0, 1.5, 3.0), 90.0); }},
      {{"above-random", "Fig. 3", "target above the start, random initial conditions"},
       [](Config& c) { base(c, Vec3(2.0, 1.5, 3.0), 90.0); random_ic(c, 4); }},
      {{"below", "Fig. 4", "target below the start, favourable initial conditions"},
       [](Config& c) { base(c, Vec3(2.0, 1.5, -3.0), 90.0); }},
      {{"below-random", "Fig. 5", "target below the start, random initial conditions"},
       [](Config& c) { base(c, Vec3(2.0, 1.5, -3.0), 90.0); random_ic(c, 5); }},
      {{"horizontal", "Fig. 6", "target at the same height, favourable initial conditions"},
       [](Config& c) { base(c, Vec3(4.0, 0.0, 0.0), 90.0); }},
      {{"horizontal-random", "Fig. 7", "target at the same height, random initial conditions"},
       [](Config& c) { base(c, Vec3(4.0, 0.0, 0.0), 90.0); random_ic(c, 7); }},
      {{"vertical", "Fig. 8", "target vertically below the start, favourable initial conditions"},
       [](Config& c) { base(c, Vec3(0.0, 0.0, -3.0), 90.0); }},
      {{"vertical-random", "Fig. 9", "target vertically below the start, random initial conditions"},
       [](Config& c) { base(c, Vec3(0.0, 0.0, -3.0), 90.0); random_ic(c, 6); }},
      {{"impulse-single", "Fig. 10", "one impulsive force (eq. 72) during the approach"},
       [](Config& c) {
         base(c, Vec3(4.0, 2.0, 2.0), 100.0);
         c.disturbance.impulses = {Impulse{10.0, 0.0, Vec3(2.9, -1.7, 2.2)}};
       }},
      {{"impulse-double", "Fig. 11", "two impulsive forces at two instants of the approach"},
       [](Config& c) {
         base(c, Vec3(4.0, 2.0, 2.0), 100.0);
         c.disturbance.impulses = {Impulse{8.0, 0.0, Vec3(2.9, -1.7, 2.2)},
                                   Impulse{25.0, 0.0, Vec3(-2.4, 3.1, -1.3)}};
       }},
      {{"impulse-after-arrival", "Fig. 12", "an impulsive force after the drone has reached the target"},
       [](Config& c) {
         base(c, Vec3(4.0, 2.0, 2.0), 140.0);
         c.disturbance.impulses = {Impulse{80.0, 0.0, Vec3(-3.0, 2.6, 1.9)}};
       }},
      {{"shift-on-approach-1", "Fig. 13", "targets shift within 30 cm of the current one, gain set 1"},
       [](Config& c) {
         base(c, Vec3(3.0, 0.0, 1.0), 150.0);
         c.target.list = shift_points();
         c.target.mode = TargetMode::on_approach;
       }},
      {{"shift-on-approach-2", "Fig. 14", "targets shift within 30 cm of the current one, gain set 2"},
       [](Config& c) {
         base(c, Vec3(3.0, 0.0, 1.0), 150.0);
         c.target.list = shift_points();
         c.target.mode = TargetMode::on_approach;
         c.gains = gain_set_2();
       }},
      {{"shift-random-1", "Fig. 15", "targets shift at seeded random times, gain set 1"},
       [](Config& c) {
         base(c, Vec3(3.0, 0.0, 1.0), 150.0);
         c.target.list = shift_points();
         c.target.mode = TargetMode::timed;
         c.sim.seed = 15;
       }},
      {{"shift-random-2", "Fig. 16", "targets shift at seeded random times, gain set 2"},
       [](Config& c) {
         base(c, Vec3(3.0, 0.0, 1.0), 150.0);
         c.target.list = shift_points();
         c.target.mode = TargetMode::timed;
         c.gains = gain_set_2();
         c.sim.seed = 16;
       }},
  };
  return e;
}

// The obstacle scenarios (docs/scenarios.md#obstacles): beyond the paper, whose Section 3 flies
// attractive fields only. Each is the catalog's horizontal flight (4 m along x, or 5 m for the
// slalom) with the default gains and a layout of spheres (obstacles.spheres) or a forbidden
// attitude (attitude.forbidden) in the way. They are not part of the paper's catalog
// (scenario_catalog(): reproduce, compare, optimize and the golden files fly that one).
//
// The repulsion (obstacles.Cr = 0.4 rad/s^2, obstacles.lr = 0.2 m) is the scenarios' own: the
// field of a sphere reaches the target too and moves the equilibrium off it by about
// Cr exp(-s_t / lr) / C2 (s_t: the target's clearance), so the range must be short against the
// target's clearance (here < 3 mm of offset) and the strength large enough to turn the drone
// (which overshoots a 4 m step by about 1.5 m with the paper's weak damping) before contact.
void spheres(Config& c, std::vector<SphereSpec> s) {
  c.obstacles.spheres = std::move(s);
  c.obstacles.Cr = 0.4;
  c.obstacles.lr = 0.2;
}
SphereSpec ball(double x, double y, double z, double r) { return SphereSpec{Vec3(x, y, z), r, {}, {}}; }

const std::vector<Entry>& obstacle_entries() {
  static const std::vector<Entry> e{
      {{"obstacle-between", "obstacles", "one sphere across the straight path to the target: flown around"},
       [](Config& c) {
         base(c, Vec3(4.0, 0.0, 0.0), 80.0);
         // Off the axis by less than its radius: the straight segment crosses it, and the flight
         // is not symmetric about the axis (centred on it, the sphere would hold the flight at a
         // saddle of the field on the axis until round-off moves it off sideways).
         spheres(c, {ball(1.6, 0.2, 0.0, 0.45)});
       }},
      {{"obstacle-slalom", "obstacles", "three spheres alternating about the path: a slalom"},
       [](Config& c) {
         base(c, Vec3(5.0, 0.0, 0.0), 90.0);
         spheres(c, {ball(1.0, 0.3, 0.0, 0.3), ball(2.0, -0.3, 0.0, 0.3), ball(3.0, 0.3, 0.0, 0.3)});
       }},
      {{"obstacle-gap", "obstacles", "a wall of spheres across the path with one gap"},
       [](Config& c) {
         base(c, Vec3(4.0, 0.0, 0.0), 80.0);
         std::vector<SphereSpec> wall;
         for (const double y : {-2.4, -1.7, -1.0, 1.0, 1.7, 2.4}) wall.push_back(ball(1.5, y, 0.0, 0.35));
         spheres(c, wall);
       }},
      {{"obstacle-trap", "obstacles", "a cup of nine spheres facing the start: the paper's gains stall in front of it"},
       [](Config& c) {
         base(c, Vec3(6.0, 0.0, 0.0), 90.0);
         // A sphere on the path and two rings of four around it, each nearer and wider: in front
         // of the cup the field has a local minimum in every direction. One sphere alone gives a
         // saddle, which the flight leaves sideways or vertically (docs/obstacles.md); a cup of
         // one ring still lets starts 0.2 m off the axis slide round it. A range of 0.3 m keeps
         // the stall stable (with 0.25 m the paper's weakly damped law oscillates about it with a
         // growing amplitude); it also moves the equilibrium at the target by 5.2 cm, beyond the
         // default sim.arrive_tol, hence 0.1 m here, so that the flights that go round the cup
         // count as arrived (with 0.05 m they stop as trapped 5 cm from the target).
         std::vector<SphereSpec> cup{ball(3.3, 0.0, 0.0, 0.35)};
         for (const auto& [x, off] : {std::pair{2.8, 0.65}, std::pair{2.3, 1.0}})
           for (const Vec3& d : {Vec3(0, off, 0), Vec3(0, -off, 0), Vec3(0, 0, off), Vec3(0, 0, -off)})
             cup.push_back(ball(x, d.y(), d.z(), 0.35));
         spheres(c, cup);
         c.obstacles.lr = 0.3;
         c.sim.arrive_tol = 0.1;
       }},
      {{"forbidden-attitude", "obstacles", "a forbidden attitude on the tilt of a faster horizontal flight"},
       [](Config& c) {
         base(c, Vec3(4.0, 0.0, 0.0), 90.0);
         // gains.C2 = 0.1 tilts the drone by 7.1 deg about +y at t = 1.6 s (rotation vector
         // (0, 0.1236, 0)); the forbidden attitude sits there. Its range is short against its
         // distance from hover (d(I, R_k) = 0.17 rad), so hovering at the target is undisturbed.
         c.gains.C2 = 0.1;
         c.attitude.forbidden = {Vec3(0.0, 0.12, 0.0)};
         c.attitude.Cr = 0.2;
         c.attitude.lr = 0.02;
       }},
      {{"obstacle-field", "obstacles", "three random spheres about the path, a new field and start per seed"},
       [](Config& c) {
         base(c, Vec3(6.0, 0.0, 0.0), 100.0);
         random_ic(c, 7);  // random initial conditions (Fig. 7's seed)
         spheres(c, {});
         c.obstacles.random_count = 3;
         // Fixed, so the fields depend on the seed alone (not on the gains a search varies): the
         // derived value at these gains is 0.2 ln(2 * 3 * 0.4 / (0.02 * 0.05)) = 1.556 m; at 1.6 m
         // the three spheres together move the equilibrium at the target by 2.0 cm at most.
         c.obstacles.random_keep_out = 1.6;
         // A start tilted by init.random's 20 deg accelerates at g tan 20 deg = 3.6 m/s^2 and
         // reaches 2 m/s before it levels: into a sphere near the start whatever the position
         // gains. At most 5 deg (0.86 m/s^2), and no sphere within 1 m of the start, the field
         // tests the avoidance rather than the recovery from the start.
         c.init.tilt_max_deg = 5.0;
         c.obstacles.random_start_keep_out = 1.0;
         // Two spheres that touch or nearly touch make a pocket between them whose pushes cancel
         // across it: the drone slides in. A gap of two body radii leaves a passage instead.
         c.obstacles.random_separation = 0.66;
       }},
  };
  return e;
}

/// Both lists: the paper's, then the obstacle scenarios.
template <class F>
const Entry* find_entry(const std::string& name, F&& each) {
  for (const auto* list : {&entries(), &obstacle_entries()})
    for (const auto& e : *list) {
      each(e);
      if (e.info.name == name) return &e;
    }
  return nullptr;
}

}  // namespace

const std::vector<Scenario>& obstacle_catalog() {
  static const std::vector<Scenario> list = [] {
    std::vector<Scenario> v;
    for (const auto& e : obstacle_entries()) v.push_back(e.info);
    return v;
  }();
  return list;
}

const std::vector<Scenario>& scenario_catalog() {
  static const std::vector<Scenario> list = [] {
    std::vector<Scenario> v;
    for (const auto& e : entries()) v.push_back(e.info);
    return v;
  }();
  return list;
}

std::vector<std::string> scenario_names() {
  std::vector<std::string> names;
  for (const auto& e : entries()) names.push_back(e.info.name);
  return names;
}

void apply_scenario(Config& cfg, const std::string& name, const std::string& option) {
  if (const Entry* e = find_entry(name, [](const Entry&) {})) {
    e->apply(cfg);
    cfg.scenario = name;
    return;
  }
  std::string valid;
  find_entry("", [&](const Entry& e) { valid += (valid.empty() ? "" : ", ") + e.info.name; });
  throw ConfigError(option + ": unknown scenario '" + name + "' (valid: " + valid + ")");
}

Config scenario_config(const std::string& name, const std::string& option) {
  Config c;
  apply_scenario(c, name, option);
  return c;
}

}  // namespace varp
