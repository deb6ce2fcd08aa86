// Monte Carlo over the levels of one parameter (levels.hpp).
#include <set>
#include <stdexcept>

#include "varp/sim/files.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/json_writer.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/suggest.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/studies/montecarlo/levels.hpp"
#include "varp/version.hpp"

namespace varp::studies {

namespace {

std::string vary_trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

/// "level-K" (K from 1), the directory of level k.
std::string level_dir(std::size_t k) { return "level-" + std::to_string(k + 1); }

std::string levels_fingerprint(const MonteCarloOptions& o, const MonteCarloVary& v, const Config& base) {
  std::string f = "vary = " + v.param + "\n";
  for (const auto& x : v.values) f += "value = " + x + "\n";
  return montecarlo_fingerprint(o, base) + f;
}

}  // namespace

MonteCarloVary parse_vary(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw ConfigError("--vary: expected NAME=V1;V2;... (a parameter and its values), got '" + text + "'");
  MonteCarloVary v;
  v.param = vary_trim(text.substr(0, eq));
  if (!find_param(v.param))
    throw ConfigError("--vary: unknown parameter '" + v.param + "'" + text::did_you_mean(v.param, param_names()));
  if (v.param == "sim.seed" || v.param == "init.random")
    throw ConfigError("--vary: " + v.param + " is set per flight by the Monte Carlo itself");
  std::set<std::string> seen;
  std::string rest = text.substr(eq + 1);
  for (std::size_t start = 0;;) {
    const auto semi = rest.find(';', start);
    const std::string item = vary_trim(rest.substr(start, semi == std::string::npos ? std::string::npos : semi - start));
    const std::string which = "value " + std::to_string(v.values.size() + 1);
    if (item.empty()) throw ConfigError("--vary: " + which + " of " + v.param + " is empty");
    if (!seen.insert(item).second) throw ConfigError("--vary: " + which + " of " + v.param + " ('" + item + "') is repeated");
    v.values.push_back(item);
    if (semi == std::string::npos) break;
    start = semi + 1;
  }
  return v;
}

Config level_config(const Config& base, const MonteCarloVary& v, std::size_t k) {
  Config c = base;
  try {
    set_param(c, v.param, v.values.at(k));
    validate(c);
  } catch (const ConfigError& e) {
    throw ConfigError("--vary: " + v.param + "=" + v.values.at(k) + ": " + e.what());
  }
  return c;
}

void check_montecarlo_levels(const MonteCarloOptions& o, const MonteCarloVary& v, const Config& base) {
  for (std::size_t k = 0; k < v.values.size(); ++k) {
    const Config c = level_config(base, v, k);
    try {
      check_montecarlo(o, c);
    } catch (const ConfigError& e) {
      throw ConfigError("--vary: " + v.param + "=" + v.values[k] + ": " + e.what());
    }
  }
}

MonteCarloLevels run_montecarlo_levels(const MonteCarloOptions& o, const MonteCarloVary& v, const Config& base,
                                       engine::Context& ctx) {
  check_montecarlo_levels(o, v, base);
  MonteCarloLevels r;
  r.options = o;
  r.vary = v;
  r.base = base;
  r.base.init.random = true;
  std::vector<Config> level;
  for (std::size_t k = 0; k < v.values.size(); ++k) level.push_back(level_config(r.base, v, k));
  ctx.begin("montecarlo", levels_fingerprint(o, v, r.base));
  const std::size_t n = o.samples;
  // One map over levels x flights (level-major), so the threads stay busy across levels.
  std::vector<MonteCarloSample> all = ctx.map<MonteCarloSample>("samples", n * level.size(), [&](std::size_t j) {
    const Config c = montecarlo_flight_config(level[j / n], o.seed, j % n);
    return MonteCarloSample::of(j % n, c.sim.seed, run_flight(c));
  });
  for (std::size_t k = 0; k < level.size(); ++k) {
    const auto first = all.begin() + static_cast<std::ptrdiff_t>(k * n);
    r.levels.push_back(montecarlo_result(o, level[k], {first, first + static_cast<std::ptrdiff_t>(n)}));
  }
  r.evaluated = ctx.evaluated();
  r.resumed = ctx.resumed();
  return r;
}

namespace {

const std::vector<std::string>& level_median_columns() {
  static const std::vector<std::string> c{"time_to_target", "peak_effort", "max_tilt_deg"};
  return c;
}

/// Station keeping over the flights that arrived (under wind): the medians of the per-flight mean
/// and worst distances, and the worst of all; empty without any.
struct StationKeepingStats {
  std::optional<double> mean_median, max_median, max_worst;
};
StationKeepingStats station_keeping_stats(const std::vector<MonteCarloSample>& samples) {
  std::vector<double> mean, max;
  for (const auto& m : samples)
    if (m.station_keeping_mean && m.station_keeping_max) {
      mean.push_back(*m.station_keeping_mean);
      max.push_back(*m.station_keeping_max);
    }
  StationKeepingStats k;
  if (mean.empty()) return k;
  k.mean_median = engine::distribution(mean).median;
  const engine::Distribution d = engine::distribution(max);
  k.max_median = d.median;
  k.max_worst = d.max;
  return k;
}

std::string levels_csv(const MonteCarloLevels& r) {
  std::string s = "level,dir," + r.vary.param + ",samples,successes,success_rate,wilson_lower,wilson_upper,settled,realizable";
  for (const auto& [status, count] : r.levels.front().by_status) s += "," + status;
  for (const auto& c : level_median_columns()) s += "," + c + "_median";
  s += ",time_to_target_q95,station_keeping_mean_median,station_keeping_max_median,station_keeping_max_worst";
  for (const char* o : {"collision", "trapped"}) s += std::string(",") + o + "_rate," + o + "_lower," + o + "_upper";
  s += ",min_clearance_min\n";
  for (std::size_t k = 0; k < r.levels.size(); ++k) {
    const MonteCarloResult& m = r.levels[k];
    s += std::to_string(k + 1) + "," + level_dir(k) + "," + csv_quote(r.vary.values[k]) + "," +
         std::to_string(m.samples.size()) + "," + std::to_string(m.successes) + "," + format_number(m.rate) + "," +
         format_number(m.interval.first) + "," + format_number(m.interval.second) + "," + std::to_string(m.settled) +
         "," + std::to_string(m.realizable);
    for (const auto& [status, count] : m.by_status) {
      s += ',';
      s += std::to_string(count);
    }
    for (const auto& c : level_median_columns()) {
      s += ',';
      s += format_number(m.distributions.at(c).median);
    }
    s += ',';
    s += format_number(m.distributions.at("time_to_target").q95);
    const StationKeepingStats keep = station_keeping_stats(m.samples);
    for (const auto& x : {keep.mean_median, keep.max_median, keep.max_worst}) {
      s += ',';
      s += format_number(x);
    }
    for (const char* o : {"collision", "trapped"}) {
      const OutcomeRate& rate = m.outcomes.at(o);
      s += ',' + format_number(rate.rate) + ',' + format_number(rate.interval.first) + ',' +
           format_number(rate.interval.second);
    }
    s += ',' + format_number(m.distributions.at("min_clearance").min) + '\n';
  }
  return s;
}

std::string levels_json(const MonteCarloLevels& r) {
  JsonWriter j;
  j.begin_object();
  j.key("study").value("montecarlo");
  j.key("version").value(VARP_VERSION);
  j.key("scenario");
  if (r.base.scenario.empty())
    j.null();
  else
    j.value(r.base.scenario);
  j.key("vary").value(r.vary.param);
  j.key("samples_per_level").value(r.options.samples);
  j.key("seed").value(r.options.seed);
  j.key("flight_seeds").value("sim.seed of flight i = derive_seed(seed, i) at every level (common random numbers)");
  j.key("success_rule").value(to_string(kMonteCarloSuccess));
  j.key("success_definition").value(success_definition(kMonteCarloSuccess));
  j.key("levels").begin_array();
  for (std::size_t k = 0; k < r.levels.size(); ++k) {
    const MonteCarloResult& m = r.levels[k];
    j.begin_object();
    j.key("value").value(r.vary.values[k]);
    j.key("dir").value(level_dir(k));
    j.key("successes").value(m.successes);
    j.key("success_rate").value(m.rate);
    j.key("wilson_95").begin_array(true).value(m.interval.first).value(m.interval.second).end_array();
    j.key("settled").value(m.settled);
    for (const char* o : {"collision", "trapped"}) {
      const OutcomeRate& rate = m.outcomes.at(o);
      j.key(std::string(o) + "_count").value(rate.count);
      j.key(std::string(o) + "_rate").value(rate.rate);
      j.key(std::string(o) + "_wilson_95").begin_array(true).value(rate.interval.first).value(rate.interval.second).end_array();
    }
    j.key("time_to_target_median").value(m.distributions.at("time_to_target").median);
    j.end_object();
  }
  j.end_array();
  j.key("files").begin_array(true);
  for (const auto& f : montecarlo_levels_files()) j.value(f);
  j.end_array();
  j.end_object();
  return j.str();
}

}  // namespace

const std::vector<std::string>& montecarlo_levels_files() {
  static const std::vector<std::string> f{"levels.csv", "summary.json", "config.ini", "manifest.json"};
  return f;
}

std::filesystem::path write_montecarlo_levels(const MonteCarloLevels& r, const engine::RunRecord& run,
                                              const std::filesystem::path& out) {
  OutputDir dir(out);
  for (std::size_t k = 0; k < r.levels.size(); ++k) write_montecarlo(r.levels[k], run, dir.path() / level_dir(k));
  write_file_atomic(dir.path() / "levels.csv", levels_csv(r));
  write_file_atomic(dir.path() / "summary.json", levels_json(r));
  engine::write_run_files(dir.path(), run, r.base, montecarlo_levels_files());
  dir.commit();
  return dir.final_path();
}

}  // namespace varp::studies
