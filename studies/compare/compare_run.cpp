// run_compare and the checks of its options (compare.hpp).
#include <algorithm>

#include "varp/model/random.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/compare/compare.hpp"
#include "varp/studies/engine/flight_obstacles_check.hpp"

namespace varp::studies {

namespace {

constexpr std::size_t kMaxRandomFlights = 1000000;

/// Refuse a name listed twice under `option` (the command line keeps the first of each; a C++
/// caller could repeat one, and rows are told apart by their law and flight names).
void check_unique(const std::vector<std::string>& names, const std::string& option) {
  for (auto it = names.begin(); it != names.end(); ++it)
    if (std::find(names.begin(), it, *it) != it) throw ConfigError(option + ": '" + *it + "' given twice");
}

/// Catalog scenario `name`, the overrides and the plant; an unknown name reported under `option`.
Config scenario_config(const CompareOptions& o, const std::string& name, const std::string& option) {
  Config c;
  apply_scenario(c, name, option);
  if (o.overrides) o.overrides(c);
  c.controller.plant = o.plant;
  return c;
}

}  // namespace

bool rotors_act(const std::string& plant) { return plant != "ideal"; }

Success compare_success_rule(const std::string& plant) {
  return rotors_act(plant) ? Success::met_target : Success::met_target_within_limits;
}

Config compare_base(const CompareOptions& o) {
  Config c;
  if (o.overrides) o.overrides(c);
  c.controller.plant = o.plant;
  return c;
}

std::string compare_warning(const CompareOptions& o) {
  const Config c = compare_base(o);
  if (!rotors_act(o.plant) || c.vehicle.motor_tau <= 0.0 || c.vehicle.rotor_spin != RotorSpin::paper)
    return "";
  return "rotors plant with motor lag and vehicle.rotor_spin=paper: eq. (26)'s spin signs make yaw unstable "
         "at hover for every law (README \"Plants and control laws\"); --vehicle.rotor_spin=physical is the "
         "physical convention";
}

void check_compare_options(const CompareOptions& o) {
  const std::string laws = text::join(law_names());
  if (o.laws.empty()) throw ConfigError("--laws: no law given (valid: " + laws + ")");
  for (const auto& l : o.laws)
    if (!text::contains(law_names(), l))
      throw ConfigError("--laws: unknown control law '" + l + "' (valid: " + laws + ")");
  check_unique(o.laws, "--laws");
  check_unique(o.scenarios, "--scenarios");
  if (!text::contains(plant_names(), o.plant))
    throw ConfigError("--plant: unknown plant '" + o.plant + "' (valid: " + text::join(plant_names()) + ")");
  if (o.montecarlo > kMaxRandomFlights) throw ConfigError("--montecarlo: at most 1000000 flights");
}

std::vector<CompareFlight> compare_flights(const CompareOptions& o) {
  std::vector<CompareFlight> flights;
  for (const auto& s : o.scenarios) flights.push_back({s, s, false, scenario_config(o, s, "--scenarios")});
  if (o.montecarlo > 0) {
    const Config mc = scenario_config(o, o.montecarlo_scenario, "--montecarlo-scenario");
    for (std::size_t i = 0; i < o.montecarlo; ++i) {
      CompareFlight f{o.montecarlo_scenario + "/mc" + std::to_string(i), o.montecarlo_scenario, true, mc};
      f.cfg.init.random = true;
      f.cfg.sim.seed = derive_seed(o.seed, i);
      flights.push_back(std::move(f));
    }
  }
  if (flights.empty()) throw ConfigError("--scenarios: no flight to fly (none, and --montecarlo 0)");
  return flights;
}

void validate_compare(const CompareOptions& o, const std::vector<CompareFlight>& flights) {
  for (const auto& f : flights) engine::check_flight_obstacles(f.cfg, "compare flight " + f.name);
  for (const auto& l : o.laws)
    for (const auto& f : flights) {
      Config c = f.cfg;
      c.controller.law = l;
      validate(c);
    }
}

std::string compare_fingerprint(const CompareOptions& o, const std::vector<CompareFlight>& flights) {
  std::string fp = "varp compare 2\nlaws = " + text::join(o.laws, ",") + "\nplant = " + o.plant +
                   "\nscenarios = " + text::join(o.scenarios, ",") +
                   "\nmontecarlo = " + std::to_string(o.montecarlo) +
                   "\nmontecarlo_scenario = " + o.montecarlo_scenario +
                   "\nseed = " + std::to_string(o.seed) + "\n";
  for (const auto& f : flights)
    if (!f.random) fp += "[flight " + f.name + "]\n" + to_ini(f.cfg);
  if (o.montecarlo > 0) fp += "[montecarlo]\n" + to_ini(flights.back().cfg);
  return fp;
}

CompareResult run_compare(const CompareOptions& o, engine::Context& ctx) {
  check_compare_options(o);
  CompareResult r;
  r.options = o;
  r.base = compare_base(o);
  r.flights = compare_flights(o);
  validate_compare(o, r.flights);
  const std::size_t F = r.flights.size();
  const Success rule = compare_success_rule(o.plant);
  ctx.begin("compare", compare_fingerprint(o, r.flights));
  r.rows = ctx.map<CompareRow>("flights", o.laws.size() * F, [&](std::size_t k) {
    const std::string& law = o.laws[k / F];
    const CompareFlight& f = r.flights[k % F];
    Config c = f.cfg;
    c.controller.law = law;
    return CompareRow::of(law, f, run_flight(c), rule);
  });
  for (const auto& l : o.laws) r.laws.push_back(aggregate_law(l, r.rows));
  for (const auto& row : r.rows) r.successes += row.success;
  r.evaluated = ctx.evaluated();
  r.resumed = ctx.resumed();
  return r;
}

}  // namespace varp::studies
