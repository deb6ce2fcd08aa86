// The flights of `varp optimize`: the scenario set flown at every evaluation (catalog scenarios,
// then random-initial-condition flights of one scenario with sim.seed = derive_seed(seed, i)) and
// the held-out flights of the validation (seeds derive_seed(seed, kValidationOffset + i)). The
// set is the same at every evaluation: common random numbers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/config.hpp"
#include "varp/studies/engine/context.hpp"
#include "varp/studies/optimize/mismatch.hpp"
#include "varp/studies/optimize/objective.hpp"
#include "varp/studies/optimize/variables.hpp"

namespace varp::studies {

constexpr std::uint64_t kValidationOffset = 1000000;  // held-out seeds: derive_seed(seed, offset + i)
constexpr std::size_t kMaxRandom = 100000;            // random and held-out flights: at most this many

struct ScenarioSetOptions {
  std::vector<std::string> scenarios = scenario_names();  // --scenarios (repeats kept once)
  std::size_t random = 0;                                         // --random
  std::string random_scenario = "horizontal";                     // --random-scenario
  std::size_t validate = 20;                                      // --validate (held-out flights)
  /// Applied on top of each catalog scenario (the command line: the --config file, then the
  /// parameter flags); nothing by default.
  std::function<void(Config&)> overrides;
};

struct Flight {
  std::string name;      // scenario, or "<scenario>/rand<i>", "<scenario>/val<i>"
  std::string scenario;  // the catalog entry it starts from
  Config cfg;            // with the start values (the decision variables are set per evaluation)
  std::optional<Mismatch> mismatch;  // applied after the decision variables (a robust set's flights)
};

struct ScenarioSet {
  std::vector<std::string> scenarios;  // the catalog scenarios of the set, in order
  std::size_t random = 0;              // random flights after them
  std::string random_scenario;
  std::vector<Flight> flights;   // the set: the scenarios, then the random flights
  std::vector<Flight> held_out;  // the validation flights
  // With --robust K (add_mismatches): the K mismatches, the set under each of them (what the
  // robust search flies, K x flights) and the held-out mismatches of the validation.
  std::vector<Mismatch> mismatches, held_out_mismatches;
  std::vector<Flight> robust;
  /// The flights of one evaluation of the search: the robust set, or else the set.
  const std::vector<Flight>& searched() const { return robust.empty() ? flights : robust; }
};

/// The random fields of a search are those of its start point: the derived keep-out
/// (random_keep_out_m) depends on obstacles.Cr, obstacles.lr and gains.C2, which the search may
/// vary, and fields that moved with them would make the objective jump (docs/obstacles.md). cfg
/// gets the derived keep-out of `start` when it has random spheres and no keep-out of its own;
/// returns whether it did.
bool pin_random_fields(Config& cfg, const Config& start);

/// Check the counts (ConfigError naming --random or --validate above kMaxRandom).
void check_scenario_options(const ScenarioSetOptions& o);

/// The flights (random flight i: sim.seed = derive_seed(seed, i)), each with the start values of
/// vars and validated. Throws ConfigError naming
/// --scenarios or --random-scenario (an unknown scenario), --scenarios (an empty set) or the
/// parameter a flight's configuration breaks.
ScenarioSet make_scenario_set(const ScenarioSetOptions& o, std::uint64_t seed, const std::vector<Variable>& vars);

/// Every flight under every mismatch: block k is `flights` under ms[k], flight "<name>@<tag><k>".
/// Each is validated with the start values and its mismatch (ConfigError "--robust: mismatch k
/// (...): <the parameter it breaks>").
std::vector<Flight> under_mismatches(const std::vector<Flight>& flights, const std::vector<Mismatch>& ms,
                                     const char* tag);

/// Draw the K mismatches of o (derive_seed(seed, kMismatchOffset + k)) and K held-out ones
/// (kHeldOutMismatchOffset), and the robust set; nothing without o.mismatches.
void add_mismatches(ScenarioSet& set, const RobustOptions& o, std::uint64_t seed);

/// Fly `flights` at physical point x of vars, on ctx's threads and ranks; the rows in order.
std::vector<FlightResult> fly(engine::Context& ctx, const std::vector<Flight>& flights,
                              const std::vector<Variable>& vars, const std::vector<double>& x,
                              const ObjectiveSpec& o);

/// Fly `flights` at each of `points` in one map over every (point, flight) pair, so that the
/// threads share the whole batch; rows[k][i] is flight i at point k, the same as fly at point k.
std::vector<std::vector<FlightResult>> fly_points(engine::Context& ctx, const std::vector<Flight>& flights,
                                                  const std::vector<Variable>& vars,
                                                  const std::vector<std::vector<double>>& points,
                                                  const ObjectiveSpec& o);

}  // namespace varp::studies
