#include "varp/sim/catalog.hpp"

#include <functional>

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

}  // namespace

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
  for (const auto& e : entries()) {
    if (e.info.name == name) {
      e.apply(cfg);
      cfg.scenario = name;
      return;
    }
  }
  std::string valid;
  for (const auto& e : entries()) valid += (valid.empty() ? "" : ", ") + e.info.name;
  throw ConfigError(option + ": unknown scenario '" + name + "' (valid: " + valid + ")");
}

Config scenario_config(const std::string& name, const std::string& option) {
  Config c;
  apply_scenario(c, name, option);
  return c;
}

}  // namespace varp
