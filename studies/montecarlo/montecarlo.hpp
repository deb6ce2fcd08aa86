// Monte Carlo: N flights of a base configuration with random initial conditions (init.random,
// the distribution of config.hpp); flight i has sim.seed = derive_seed(seed, i), so its initial
// state and its random impulses (disturbance.random_*) are a pure function of the study seed and i.
//
// Success of a flight: kMonteCarloSuccess = met_target_within_limits (summary.hpp: status ok,
// settled, realizable): the random initial conditions probe the band too, so a flight that settled
// only through unrealizable rotor speeds (or clipped ones) is a failure here. The
// study reports the success rate with its 95 % Wilson score interval, the distributions of time to
// target (settled flights), peak effort, max tilt, min and max rotor speed (every flight), and the
// failures with a `varp simulate` command line that replays each one exactly. With obstacles it
// also reports the collision and trapped rates with their Wilson intervals and each flight's
// min_clearance (the random obstacles of obstacles.random_* are drawn per flight from its sim.seed).
//
//   MonteCarloOptions o;  o.samples = 200;
//   engine::Context ctx(2);
//   const MonteCarloResult r = run_montecarlo(o, base, ctx);   // r.rate, r.interval, r.samples
//   write_montecarlo(r, record, "mc");                          // samples.csv, summary.json, ...
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/sim/summary.hpp"
#include "varp/studies/engine/context.hpp"
#include "varp/studies/engine/run_record.hpp"
#include "varp/studies/engine/statistics.hpp"

namespace varp::studies {

/// The success rule of every Monte Carlo flight (summary.json names it: success_rule).
inline constexpr Success kMonteCarloSuccess = Success::met_target_within_limits;

struct MonteCarloOptions {
  std::size_t samples = 1000;
  std::uint64_t seed = 1;  // flight i: sim.seed = derive_seed(seed, i)
};

/// One flight of the study: a samples.csv row.
struct MonteCarloSample {
  std::size_t index = 0;
  std::uint64_t seed = 0;
  FlightStatus status = FlightStatus::ok;
  bool success = false;
  std::optional<double> time_to_target, first_arrival;
  double final_distance = 0.0;
  int targets_reached = 0;
  double max_tilt_deg = 0.0, peak_effort = 0.0, integrated_effort = 0.0;
  double min_rotor_speed = 0.0, max_rotor_speed = 0.0;
  bool realizable = false;
  double unrealizable_time = 0.0, t_end = 0.0;
  double init_tilt_deg = 0.0, init_omega = 0.0, init_speed = 0.0;
  // Station keeping (under wind): the mean and worst distance after the first arrival (m).
  std::optional<double> station_keeping_mean, station_keeping_max;
  // With obstacles (docs/obstacles.md): the smallest clearance over the flight (m, negative after a
  // collision: the penetration on the last chord), which obstacle (0-based) and when (s).
  std::optional<double> min_clearance;
  std::optional<int> min_clearance_obstacle;
  std::optional<double> min_clearance_t;
  std::string reason;

  static MonteCarloSample of(std::size_t index, std::uint64_t seed, const Summary& s);
  /// The samples.csv row (no newline); from_text(to_text()) gives back the same sample.
  std::string to_text() const;
  static MonteCarloSample from_text(std::string_view row);
};

/// samples.csv's header (no newline).
std::string montecarlo_sample_header();

/// A rate k / n with its 95 % Wilson score interval.
struct OutcomeRate {
  std::size_t count = 0;
  double rate = 0.0;
  std::pair<double, double> interval;
  static OutcomeRate of(std::size_t k, std::size_t n);
};

/// The outcomes whose rates the study reports (summary.json `outcomes`, levels.csv): success
/// (kMonteCarloSuccess), collision and trapped (the flight statuses of that name). A flight has at
/// most one of them; the rest are other failures (diverged, not settled, unrealizable, ...).
const std::vector<std::string>& montecarlo_outcomes();

struct MonteCarloResult {
  MonteCarloOptions options;
  Config base;  // init.random = true
  std::vector<MonteCarloSample> samples;  // index order
  std::size_t successes = 0, settled = 0, realizable = 0;
  double rate = 0.0;
  std::pair<double, double> interval;                  // 95 % Wilson
  std::map<std::string, std::size_t> by_status;        // every status, also those with 0 flights
  std::map<std::string, OutcomeRate> outcomes;         // by montecarlo_outcomes() name
  std::map<std::string, engine::Distribution> distributions;  // by samples.csv column
  std::size_t evaluated = 0, resumed = 0;              // by this process / from the partial logs
};

/// The columns whose distributions the summary reports, in order.
const std::vector<std::string>& montecarlo_distribution_columns();

/// Everything that changes the results of run_montecarlo (for Context::resume_in).
std::string montecarlo_fingerprint(const MonteCarloOptions& o, const Config& base);

/// Refuse, before any flight, what run_montecarlo would refuse: no samples, or a base that measures
/// nothing (an undisturbed flight from its target: trivial_flight_reason). Throws ConfigError.
void check_montecarlo(const MonteCarloOptions& o, const Config& base);

/// Fly the N flights of base (validated by the caller) with random initial conditions. Throws
/// what check_montecarlo throws.
MonteCarloResult run_montecarlo(const MonteCarloOptions& o, const Config& base, engine::Context& ctx);

/// The result of the flights `samples` (index order) of a Monte Carlo of base: the counts, the
/// success rate with its Wilson interval and the distributions (what run_montecarlo returns).
MonteCarloResult montecarlo_result(const MonteCarloOptions& o, const Config& base,
                                   std::vector<MonteCarloSample> samples);

/// Flight i of a Monte Carlo of base: init.random = true and sim.seed = derive_seed(seed, i).
Config montecarlo_flight_config(const Config& base, std::uint64_t seed, std::size_t i);

/// The `varp simulate` command that replays flight `seed` of the study.
std::string montecarlo_replay_command(const Config& base, const std::string& seed);

/// The files of a run, in order: samples.csv, summary.json, failures.csv, config.ini, manifest.json.
const std::vector<std::string>& montecarlo_files();

/// Write them into out (a results directory, replaced as a whole; rank 0 only).
/// Returns the directory written (out without a trailing separator).
std::filesystem::path write_montecarlo(const MonteCarloResult& r, const engine::RunRecord& run,
                                       const std::filesystem::path& out);

}  // namespace varp::studies
