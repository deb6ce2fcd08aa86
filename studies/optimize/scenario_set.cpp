// The scenario set and the held-out flights (scenario_set.hpp).
#include "varp/studies/optimize/scenario_set.hpp"

#include <algorithm>

#include "varp/model/random.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/engine/flight_obstacles_check.hpp"

namespace varp::studies {

namespace {

/// The catalog scenario `name` with the overrides and the start point of vars; an unknown name is
/// reported under `option`.
Config scenario_config(const ScenarioSetOptions& o, const std::vector<Variable>& vars, const std::string& name,
                       const std::string& option) {
  Config c;
  apply_scenario(c, name, option);
  if (o.overrides) o.overrides(c);
  for (const auto& v : vars) v.set(c, v.start);  // the start point everywhere
  pin_random_fields(c, c);  // the start point's fields for the whole search
  return c;
}

/// `count` random-initial-condition flights of the random scenario, flight i with seed
/// derive_seed(seed, offset + i), named "<scenario>/<tag><i>".
std::vector<Flight> random_flights(const ScenarioSetOptions& o, const std::vector<Variable>& vars,
                                   std::uint64_t seed, std::size_t count, std::uint64_t offset, const char* tag) {
  std::vector<Flight> flights;
  if (count == 0) return flights;
  const Config rc = scenario_config(o, vars, o.random_scenario, "--random-scenario");
  for (std::size_t i = 0; i < count; ++i) {
    Flight f{o.random_scenario + "/" + tag + std::to_string(i), o.random_scenario, rc, std::nullopt};
    f.cfg.init.random = true;
    f.cfg.sim.seed = derive_seed(seed, offset + i);
    flights.push_back(std::move(f));
  }
  return flights;
}

}  // namespace

bool pin_random_fields(Config& cfg, const Config& start) {
  if (cfg.obstacles.random_count <= 0 || cfg.obstacles.random_keep_out) return false;
  cfg.obstacles.random_keep_out = random_keep_out_m(start);
  return true;
}

void check_scenario_options(const ScenarioSetOptions& o) {
  if (o.random > kMaxRandom) throw ConfigError("--random: at most " + std::to_string(kMaxRandom) + " flights");
  if (o.validate > kMaxRandom) throw ConfigError("--validate: at most " + std::to_string(kMaxRandom) + " flights");
}

ScenarioSet make_scenario_set(const ScenarioSetOptions& o, std::uint64_t seed, const std::vector<Variable>& vars) {
  check_scenario_options(o);
  ScenarioSet set;
  for (const auto& s : o.scenarios)
    if (std::find(set.scenarios.begin(), set.scenarios.end(), s) == set.scenarios.end())
      set.scenarios.push_back(s);
  set.random = o.random;
  set.random_scenario = o.random_scenario;
  for (const auto& s : set.scenarios) set.flights.push_back({s, s, scenario_config(o, vars, s, "--scenarios"), std::nullopt});
  for (auto& f : random_flights(o, vars, seed, o.random, 0, "rand")) set.flights.push_back(std::move(f));
  if (set.flights.empty())
    throw ConfigError("--scenarios: the scenario set is empty (no catalog scenario and --random 0)");
  set.held_out = random_flights(o, vars, seed, o.validate, kValidationOffset, "val");
  for (const auto& f : set.flights) engine::check_flight_obstacles(f.cfg, "optimize flight " + f.name);
  for (const auto& f : set.held_out) engine::check_flight_obstacles(f.cfg, "optimize held-out flight " + f.name);
  for (const auto& f : set.flights) validate(f.cfg);
  for (const auto& f : set.held_out) validate(f.cfg);
  return set;
}

std::vector<Flight> under_mismatches(const std::vector<Flight>& flights, const std::vector<Mismatch>& ms,
                                     const char* tag) {
  std::vector<Flight> out;
  for (const Mismatch& mm : ms) {
    for (const Flight& f : flights) {
      Flight g = f;
      // Appended piece by piece: `"@" + tag + ...` trips a false -Wstringop-overflow of g++ 12.
      g.name += '@';
      g.name += tag;
      g.name += std::to_string(mm.index);
      g.mismatch = mm;
      Config c = g.cfg;
      apply_mismatch(mm, c);
      try {
        validate(c);
      } catch (const ConfigError& e) {
        throw ConfigError("--robust: mismatch " + std::to_string(mm.index) + " of flight " + f.name + ": " + e.what());
      }
      out.push_back(std::move(g));
    }
  }
  return out;
}

void add_mismatches(ScenarioSet& set, const RobustOptions& o, std::uint64_t seed) {
  if (!o.enabled()) return;
  set.mismatches = draw_mismatches(o.ranges, seed, o.mismatches, kMismatchOffset);
  set.held_out_mismatches = draw_mismatches(o.ranges, seed, o.mismatches, kHeldOutMismatchOffset);
  set.robust = under_mismatches(set.flights, set.mismatches, "m");
  under_mismatches(set.held_out, set.held_out_mismatches, "h");  // refuse a held-out mismatch that cannot fly
}

std::vector<FlightResult> fly(engine::Context& ctx, const std::vector<Flight>& flights,
                              const std::vector<Variable>& vars, const std::vector<double>& x,
                              const ObjectiveSpec& o) {
  return fly_points(ctx, flights, vars, {x}, o).front();
}

std::vector<std::vector<FlightResult>> fly_points(engine::Context& ctx, const std::vector<Flight>& flights,
                                                  const std::vector<Variable>& vars,
                                                  const std::vector<std::vector<double>>& points,
                                                  const ObjectiveSpec& o) {
  const std::size_t m = flights.size();
  const std::vector<FlightResult> all = ctx.map<FlightResult>("flights", points.size() * m, [&](std::size_t i) {
    Config c = flights[i % m].cfg;
    const std::vector<double>& x = points[i / m];
    for (std::size_t j = 0; j < vars.size(); ++j) vars[j].set(c, x[j]);
    if (flights[i % m].mismatch) apply_mismatch(*flights[i % m].mismatch, c);
    return FlightResult::of(run_flight(c), c, o);
  });
  std::vector<std::vector<FlightResult>> rows;
  for (std::size_t k = 0; k < points.size(); ++k)
    rows.emplace_back(all.begin() + static_cast<std::ptrdiff_t>(k * m),
                      all.begin() + static_cast<std::ptrdiff_t>((k + 1) * m));
  return rows;
}

}  // namespace varp::studies
