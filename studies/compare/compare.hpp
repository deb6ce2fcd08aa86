// Compare: a set of control laws (controller.law) flown over catalog scenarios, and optionally a
// Monte Carlo set of random-initial-condition flights, on one plant, in one table.
//
// Flights: every scenario of `scenarios`, each with its catalog configuration, then `overrides`
// on top (the CLI: --config and the parameter flags, as `varp simulate --scenario`), then the
// plant; with montecarlo = N also N flights of `montecarlo_scenario` with init.random = true and
// sim.seed = derive_seed(seed, i). Each flight is flown by every law of `laws`: item k of the
// study is law k / F on flight k % F (F flights). Success (compare_success_rule): met_target
// where the rotors act (they clip the allocated speeds), met_target_within_limits on the ideal
// plant (the allocated speeds do not act there, so they must have stayed realizable).
//
// Outputs (write_compare): compare.csv (one CompareRow per law x flight, law-major), compare.md
// (per law: successes and medians, aggregate_law; time to target per flight and law), config.ini
// (the base configuration: defaults and overrides, with the plant), manifest.json; with
// trajectories also flights/<scenario>/<law>/ for every catalog scenario (not the random
// flights), the files of `varp simulate`, flown again by the writer (the same flights: each
// summary.json equals its compare.csv row).
//
//   CompareOptions o;  o.laws = {law_names()[0]};  o.scenarios = {"horizontal"};  o.montecarlo = 4;
//   engine::Context ctx(2);
//   const CompareResult r = run_compare(o, ctx);   // r.rows, r.laws (per-law successes, medians)
//   write_compare(r, record, "cmp");               // compare.csv, compare.md, config.ini, ...
//
// The flights start from different catalog configurations, so there is no one base Config to pass
// (as run_montecarlo takes): the user's configuration is CompareOptions::overrides, applied on top
// of each scenario's.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/config.hpp"
#include "varp/sim/laws.hpp"
#include "varp/sim/summary.hpp"
#include "varp/studies/engine/context.hpp"
#include "varp/studies/engine/run_record.hpp"

namespace varp::studies {

struct CompareOptions {
  std::vector<std::string> laws = law_names();  // --laws
  std::string plant = "rotors";                 // --plant (a name of plant_names())
  std::vector<std::string> scenarios = scenario_names();  // --scenarios
  std::size_t montecarlo = 0;                   // --montecarlo: random-initial-condition flights
  std::string montecarlo_scenario = "horizontal";  // --montecarlo-scenario: where they start from
  std::uint64_t seed = 1;                       // --seed: random flight i has derive_seed(seed, i)
  bool trajectories = false;                    // --trajectories: flights/<scenario>/<law>/
  /// Applied on top of every catalog configuration and of the defaults (the base); empty: none.
  std::function<void(Config&)> overrides;
};

/// One flight of the comparison (law-independent).
struct CompareFlight {
  std::string name;      // the scenario's name, or "<scenario>/mc<i>" for random flight i
  std::string scenario;  // the catalog entry it starts from
  bool random = false;   // a random-initial-condition flight (table only, no trajectory)
  Config cfg;            // with the plant, without the law
};

/// One flight flown by one law: a compare.csv row.
struct CompareRow {
  std::string law, flight, scenario;
  std::uint64_t seed = 0;
  FlightStatus status = FlightStatus::ok;
  bool success = false, met_target = false;
  std::optional<double> time_to_target;  // settled flights only
  double final_distance = 0.0, peak_effort = 0.0, integrated_effort = 0.0, max_tilt_deg = 0.0;
  std::array<double, 4> saturation_time{};  // per rotor (s)
  double max_torque_error = 0.0, max_thrust_error = 0.0;
  bool realizable = false;
  double t_end = 0.0;
  std::optional<double> min_clearance;  // (m) with obstacles: Summary::min_clearance (negative after a collision)
  // Why the flight stopped, as compare.csv's last field holds it: csv_quote(Summary::reason), i.e.
  // quoted when it has a comma, a quote or a line break, line breaks written as spaces. Kept as
  // written (not unquoted) because a reason whose only special character was a line break is
  // quoted in the file but would not be quoted again once the line break is a space.
  std::string reason;

  /// The row of `law` on flight f with summary s, success by `rule`.
  static CompareRow of(const std::string& law, const CompareFlight& f, const Summary& s, Success rule);
  double max_saturation_time() const;
  /// The compare.csv row (no newline); from_text(to_text()) gives back the same row.
  std::string to_text() const;
  static CompareRow from_text(std::string_view row);
  bool operator==(const CompareRow&) const = default;
};

/// compare.csv's header (no newline).
std::string compare_row_header();

/// One law's line of compare.md: its successes and the medians of its metrics.
struct CompareLawSummary {
  std::string law;
  std::size_t flights = 0, successes = 0;
  std::optional<double> time_to_target;  // median over the settled flights (empty: none settled)
  // Medians over every flight of the law (empty only without flights).
  std::optional<double> final_distance, peak_effort, integrated_effort, max_tilt_deg, saturation_time,
      max_torque_error;
  // With obstacles: the flights that collided or were trapped, and the worst (smallest) clearance
  // over the law's flights with obstacles (empty without any).
  std::size_t collisions = 0, trapped = 0;
  std::optional<double> min_clearance;
};

/// The summary of `law` over its rows among `rows` (the rows of other laws are ignored; the result
/// does not depend on their order). A median of an even count is the mean of the two middle values.
CompareLawSummary aggregate_law(const std::string& law, const std::vector<CompareRow>& rows);

struct CompareResult {
  CompareOptions options;
  Config base;                          // defaults and overrides, with the plant (config.ini)
  std::vector<CompareFlight> flights;   // the catalog scenarios, then the random flights
  std::vector<CompareRow> rows;         // law-major: law l on flight k is rows[l * F + k]
  std::vector<CompareLawSummary> laws;  // in options.laws order
  std::size_t successes = 0;            // over every row
  // Flown by this process / taken from the partial logs (engine::Context counts them only when
  // resumable: both 0 without ctx.resume_in).
  std::size_t evaluated = 0, resumed = 0;
  const CompareRow& row(std::size_t law, std::size_t flight) const {
    return rows[law * flights.size() + flight];
  }
};

/// Whether the rotors act on `plant` (the allocated speeds are clipped to the band, motors lag):
/// every plant but the ideal one, where the law's thrust and torque act exactly and the allocated
/// speeds are only monitored.
bool rotors_act(const std::string& plant);
/// The success rule of a comparison on `plant` (the header comment).
Success compare_success_rule(const std::string& plant);

/// The base configuration: defaults, then o.overrides, then o.plant (config.ini, manifest.json).
Config compare_base(const CompareOptions& o);
/// A warning about the base configuration for the user ("" if none): the rotors plant with motor
/// lag and eq. (26)'s spin signs (vehicle.rotor_spin = paper), where yaw is unstable for every law.
std::string compare_warning(const CompareOptions& o);

/// Refuse options that name nothing to fly: ConfigError("--laws: unknown control law 'x' (valid:
/// ...)"), "--laws: no law given", "--laws: 'x' given twice" (also --scenarios), "--plant: unknown
/// plant ...", "--montecarlo: at most 1000000".
void check_compare_options(const CompareOptions& o);
/// The flights of o (not validated). Throws ConfigError("--scenarios: unknown scenario ...") or
/// "--montecarlo-scenario: ..." for a name not in the catalog, "--scenarios: no flight to fly".
std::vector<CompareFlight> compare_flights(const CompareOptions& o);
/// validate() every flight with every law of o (the first failure, as validate() reports it).
void validate_compare(const CompareOptions& o, const std::vector<CompareFlight>& flights);

/// Everything that changes the results of run_compare (for Context::resume_in).
std::string compare_fingerprint(const CompareOptions& o, const std::vector<CompareFlight>& flights);

/// Check o, build and validate the flights and fly every law on every flight (in parallel and
/// resumable through ctx; the same rows for any thread or rank count).
CompareResult run_compare(const CompareOptions& o, engine::Context& ctx);

/// The files of a run, in order (with trajectories also "flights/").
std::vector<std::string> compare_files(const CompareOptions& o);

/// compare.md's text.
std::string compare_markdown(const CompareResult& r);

/// Write the files into out (a results directory, replaced as a whole; rank 0 only). With
/// options.trajectories, flies the catalog flights again to write their trajectories (each flight
/// directory's manifest names run's command line, without a config file). Returns the directory
/// written (out without a trailing separator: "cmp/" gives "cmp").
std::filesystem::path write_compare(const CompareResult& r, const engine::RunRecord& run,
                                    const std::filesystem::path& out);

}  // namespace varp::studies
