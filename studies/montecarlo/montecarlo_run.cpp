// run_montecarlo and its rows (montecarlo.hpp).
#include <cstdlib>
#include <stdexcept>
#include <utility>

#include "varp/control/double_varp.hpp"
#include "varp/model/random.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/engine/flight_obstacles_check.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/montecarlo/montecarlo.hpp"

namespace varp::studies {

namespace {

/// The fields of a samples.csv row: `reason`, the last one, may hold commas (CSV-quoted).
std::vector<std::string> split_row(std::string_view row, std::size_t ncols) {
  std::vector<std::string> f;
  std::size_t pos = 0;
  while (f.size() + 1 < ncols) {
    const std::size_t c = row.find(',', pos);
    if (c == std::string_view::npos) throw std::runtime_error("montecarlo: malformed sample row '" + std::string(row) + "'");
    f.emplace_back(row.substr(pos, c - pos));
    pos = c + 1;
  }
  f.emplace_back(row.substr(pos));
  return f;
}

std::optional<double> cell(const std::string& s) {
  if (s.empty()) return std::nullopt;
  return std::strtod(s.c_str(), nullptr);
}

/// csv_quote's inverse for a field it wrote.
std::string unquote(const std::string& s) {
  if (s.size() < 2 || s.front() != '"') return s;
  std::string out;
  for (std::size_t i = 1; i + 1 < s.size(); ++i) {
    out += s[i];
    if (s[i] == '"') ++i;  // a doubled quote
  }
  return out;
}

const std::vector<std::string>& sample_columns() {
  static const std::vector<std::string> c{
      "index", "seed", "status", "success", "time_to_target", "first_arrival", "final_distance",
      "targets_reached", "max_tilt_deg", "peak_effort", "integrated_effort", "min_rotor_speed",
      "max_rotor_speed", "realizable", "unrealizable_time", "t_end", "init_tilt_deg",
      "init_omega", "init_speed", "station_keeping_mean", "station_keeping_max", "min_clearance",
      "min_clearance_obstacle", "min_clearance_t", "reason"};
  return c;
}

}  // namespace

OutcomeRate OutcomeRate::of(std::size_t k, std::size_t n) {
  OutcomeRate o;
  o.count = k;
  o.rate = static_cast<double>(k) / static_cast<double>(n);
  o.interval = engine::wilson(k, n);
  return o;
}

const std::vector<std::string>& montecarlo_outcomes() {
  static const std::vector<std::string> o{"success", "collision", "trapped"};
  return o;
}

std::string montecarlo_sample_header() { return text::join(sample_columns(), ","); }

MonteCarloSample MonteCarloSample::of(std::size_t index, std::uint64_t seed, const Summary& s) {
  MonteCarloSample m;
  m.index = index;
  m.seed = seed;
  m.status = s.status;
  m.success = succeeded(s, kMonteCarloSuccess);
  m.time_to_target = s.time_to_target;
  m.first_arrival = s.first_arrival;
  m.final_distance = s.final_distance;
  m.targets_reached = s.targets_reached;
  m.max_tilt_deg = s.max_tilt_deg;
  m.peak_effort = s.peak_effort;
  m.integrated_effort = s.integrated_effort;
  m.min_rotor_speed = s.min_rotor_speed;
  m.max_rotor_speed = s.max_rotor_speed;
  m.realizable = s.realizable;
  m.unrealizable_time = s.unrealizable_time;
  m.t_end = s.t_end;
  m.init_tilt_deg = inclination(so3::Exp(s.init_rotvec)) * 180.0 / so3::kPi;
  m.init_omega = s.init_omega.norm();
  m.init_speed = s.init_v.norm();
  if (s.station_keeping) {
    m.station_keeping_mean = s.station_keeping->mean_m;
    m.station_keeping_max = s.station_keeping->max_m;
  }
  if (s.min_clearance) {
    m.min_clearance = s.min_clearance->m;
    m.min_clearance_obstacle = s.min_clearance->obstacle;
    m.min_clearance_t = s.min_clearance->t_s;
  }
  m.reason = unquote(csv_quote(s.reason));  // line breaks as csv_quote writes them (spaces)
  return m;
}

std::string MonteCarloSample::to_text() const {
  std::string r;
  r += std::to_string(index) + ',' + std::to_string(seed) + ',' + to_string(status) + ',';
  r += success ? "1," : "0,";
  r += format_number(time_to_target) + ',' + format_number(first_arrival) + ',' + format_number(final_distance) + ',';
  r += std::to_string(targets_reached) + ',' + format_number(max_tilt_deg) + ',' + format_number(peak_effort) + ',';
  r += format_number(integrated_effort) + ',' + format_number(min_rotor_speed) + ',' + format_number(max_rotor_speed) + ',';
  r += realizable ? "1," : "0,";
  r += format_number(unrealizable_time) + ',' + format_number(t_end) + ',' + format_number(init_tilt_deg) + ',';
  r += format_number(init_omega) + ',' + format_number(init_speed) + ',' + format_number(station_keeping_mean) + ',';
  r += format_number(station_keeping_max) + ',' + format_number(min_clearance) + ',';
  r += (min_clearance_obstacle ? std::to_string(*min_clearance_obstacle) : std::string()) + ',';
  r += format_number(min_clearance_t) + ',' + csv_quote(reason);
  return r;
}

MonteCarloSample MonteCarloSample::from_text(std::string_view row) {
  const auto f = split_row(row, sample_columns().size());
  MonteCarloSample m;
  m.index = std::stoull(f[0]);
  m.seed = std::stoull(f[1]);
  m.status = parse_flight_status(f[2], "montecarlo");
  m.success = f[3] == "1";
  m.time_to_target = cell(f[4]);
  m.first_arrival = cell(f[5]);
  m.final_distance = *cell(f[6]);
  m.targets_reached = std::stoi(f[7]);
  m.max_tilt_deg = *cell(f[8]);
  m.peak_effort = *cell(f[9]);
  m.integrated_effort = *cell(f[10]);
  m.min_rotor_speed = *cell(f[11]);
  m.max_rotor_speed = *cell(f[12]);
  m.realizable = f[13] == "1";
  m.unrealizable_time = *cell(f[14]);
  m.t_end = *cell(f[15]);
  m.init_tilt_deg = *cell(f[16]);
  m.init_omega = *cell(f[17]);
  m.init_speed = *cell(f[18]);
  m.station_keeping_mean = cell(f[19]);
  m.station_keeping_max = cell(f[20]);
  m.min_clearance = cell(f[21]);
  if (!f[22].empty()) m.min_clearance_obstacle = std::stoi(f[22]);
  m.min_clearance_t = cell(f[23]);
  m.reason = unquote(f[24]);
  return m;
}

const std::vector<std::string>& montecarlo_distribution_columns() {
  static const std::vector<std::string> c{"time_to_target", "peak_effort", "max_tilt_deg", "min_rotor_speed",
                                          "max_rotor_speed", "min_clearance"};
  return c;
}

std::string montecarlo_fingerprint(const MonteCarloOptions& o, const Config& base) {
  return "varp montecarlo 2\nsamples = " + std::to_string(o.samples) + "\nseed = " + std::to_string(o.seed) +
         "\n" + to_ini(base);
}

namespace {

/// The values of one distribution column over the samples (time to target: settled flights).
std::vector<double> column_values(const std::vector<MonteCarloSample>& samples, const std::string& column) {
  std::vector<double> v;
  for (const auto& s : samples) {
    if (column == "time_to_target") {
      if (s.time_to_target) v.push_back(*s.time_to_target);
    } else if (column == "peak_effort") {
      v.push_back(s.peak_effort);
    } else if (column == "max_tilt_deg") {
      v.push_back(s.max_tilt_deg);
    } else if (column == "min_rotor_speed") {
      v.push_back(s.min_rotor_speed);
    } else if (column == "min_clearance") {
      if (s.min_clearance) v.push_back(*s.min_clearance);
    } else {
      v.push_back(s.max_rotor_speed);
    }
  }
  return v;
}

void tally(MonteCarloResult& r) {
  for (const FlightStatus st : flight_statuses()) r.by_status[to_string(st)] = 0;
  for (const auto& s : r.samples) {
    ++r.by_status[to_string(s.status)];
    r.successes += s.success;
    r.settled += s.time_to_target.has_value();
    r.realizable += s.realizable;
  }
  const std::size_t n = r.samples.size();
  r.rate = static_cast<double>(r.successes) / static_cast<double>(n);
  r.interval = engine::wilson(r.successes, n);
  r.outcomes["success"] = OutcomeRate::of(r.successes, n);
  for (const FlightStatus st : {FlightStatus::collision, FlightStatus::trapped})
    r.outcomes[to_string(st)] = OutcomeRate::of(r.by_status.at(to_string(st)), n);
  for (const auto& c : montecarlo_distribution_columns()) r.distributions[c] = engine::distribution(column_values(r.samples, c));
}

}  // namespace

void check_montecarlo(const MonteCarloOptions& o, const Config& base) {
  if (o.samples == 0) throw ConfigError("--samples: must be at least 1, got 0");
  // Random initial conditions around a start that is the target, at rest, measure nothing but a
  // hover: refuse an origin-to-origin flight.
  if (const std::string why = trivial_flight_reason(base); !why.empty())
    throw ConfigError("the base configuration measures nothing: " + why);
  // Every flight's random spheres, drawn from its own seed, before the first flight.
  engine::check_flights_obstacles(
      o.samples, [&](std::size_t i) { return montecarlo_flight_config(base, o.seed, i); },
      [&](std::size_t i) { return "Monte Carlo flight " + std::to_string(i) + " of " + std::to_string(o.samples); });
}

Config montecarlo_flight_config(const Config& base, std::uint64_t seed, std::size_t i) {
  Config c = base;
  c.init.random = true;
  c.sim.seed = derive_seed(seed, i);
  return c;
}

MonteCarloResult montecarlo_result(const MonteCarloOptions& o, const Config& base,
                                   std::vector<MonteCarloSample> samples) {
  MonteCarloResult r;
  r.options = o;
  r.base = base;
  r.base.init.random = true;
  r.samples = std::move(samples);
  tally(r);
  return r;
}

MonteCarloResult run_montecarlo(const MonteCarloOptions& o, const Config& base, engine::Context& ctx) {
  check_montecarlo(o, base);
  Config b = base;
  b.init.random = true;
  ctx.begin("montecarlo", montecarlo_fingerprint(o, b));
  std::vector<MonteCarloSample> samples = ctx.map<MonteCarloSample>("samples", o.samples, [&](std::size_t i) {
    const Config c = montecarlo_flight_config(b, o.seed, i);
    return MonteCarloSample::of(i, c.sim.seed, run_flight(c));
  });
  MonteCarloResult r = montecarlo_result(o, b, std::move(samples));
  r.evaluated = ctx.evaluated();
  r.resumed = ctx.resumed();
  return r;
}

std::string montecarlo_replay_command(const Config& base, const std::string& seed) {
  // `varp simulate` starts from kDefaultScenario when no scenario is named: name one always, so
  // that every parameter that differs from it becomes a flag.
  const std::string scenario = base.scenario.empty() ? std::string(kDefaultScenario) : base.scenario;
  const Config ref = varp::scenario_config(scenario);
  std::vector<std::string> argv{"varp", "simulate", "--scenario=" + scenario};
  for (const auto& p : param_table()) {
    if (p.name == "init.random" || p.name == "sim.seed") continue;
    const std::string v = p.get(base);
    if (v == p.get(ref)) continue;
    argv.push_back("--" + p.name + "=" + v);  // "--name=" is the empty value
  }
  argv.insert(argv.end(), {"--init.random=true", "--sim.seed=" + seed, "--out", "replay"});
  return text::shell_join(argv);
}

}  // namespace varp::studies
