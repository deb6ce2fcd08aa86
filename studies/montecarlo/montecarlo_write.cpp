// write_montecarlo (montecarlo.hpp): samples.csv, summary.json, failures.csv, config.ini, manifest.json.
#include "varp/sim/files.hpp"
#include "varp/sim/json_writer.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/studies/montecarlo/montecarlo.hpp"
#include "varp/version.hpp"

namespace varp::studies {

namespace {

std::string samples_csv(const MonteCarloResult& r) {
  std::string s = montecarlo_sample_header() + '\n';
  for (const auto& m : r.samples) s += m.to_text() + '\n';
  return s;
}

std::string failures_csv(const MonteCarloResult& r) {
  std::string s = "index,seed,status,settled,realizable,time_to_target,final_distance,reason,replay\n";
  for (const auto& m : r.samples) {
    if (m.success) continue;
    const std::string seed = std::to_string(m.seed);
    s += std::to_string(m.index) + ',' + seed + ',' + to_string(m.status) + ',' + (m.time_to_target ? "1," : "0,") +
         (m.realizable ? "1," : "0,") + (m.time_to_target ? format_number(*m.time_to_target) : std::string()) + ',' +
         format_number(m.final_distance) + ',' + csv_quote(m.reason) + ',' +
         csv_quote(montecarlo_replay_command(r.base, seed)) + '\n';
  }
  return s;
}

/// A distribution of rotor speeds (rad/s) in rpm: every statistic scales with the unit (the
/// quantiles interpolate linearly).
engine::Distribution in_rpm(engine::Distribution d) {
  for (auto* x : {&d.min, &d.q05, &d.q25, &d.median, &d.q75, &d.q95, &d.max, &d.mean})
    if (*x) **x = rad_to_rpm(**x);
  return d;
}

void write_distribution(JsonWriter& j, const engine::Distribution& d, const char* population) {
  j.begin_object();
  j.key("over").value(population);
  j.key("count").value(d.count);
  j.key("min").value(d.min);
  j.key("q05").value(d.q05);
  j.key("q25").value(d.q25);
  j.key("median").value(d.median);
  j.key("q75").value(d.q75);
  j.key("q95").value(d.q95);
  j.key("max").value(d.max);
  j.key("mean").value(d.mean);
  j.end_object();
}

void write_statistics(JsonWriter& j, const MonteCarloResult& r) {
  j.key("successes").value(r.successes);
  j.key("failures").value(r.samples.size() - r.successes);
  j.key("success_rate").value(r.rate);
  j.key("confidence_interval").begin_object();
  j.key("method").value("wilson");
  j.key("level").value(0.95);
  j.key("z").value(engine::kZ95);
  j.key("lower").value(r.interval.first);
  j.key("upper").value(r.interval.second);
  j.end_object();
  j.key("status").begin_object();
  for (const auto& [s, k] : r.by_status) j.key(s).value(k);
  j.end_object();
  // success, collision, trapped: each with its Wilson interval (not "outcomes": no "utc" outside
  // the manifest's timestamps).
  j.key("rates").begin_object();
  for (const auto& name : montecarlo_outcomes()) {
    const OutcomeRate& o = r.outcomes.at(name);
    j.key(name).begin_object();
    j.key("count").value(o.count);
    j.key("rate").value(o.rate);
    j.key("lower").value(o.interval.first);
    j.key("upper").value(o.interval.second);
    j.end_object();
  }
  j.end_object();
  j.key("settled").value(r.settled);
  j.key("realizable").value(r.realizable);
  j.key("distributions").begin_object();
  j.key("quantile_method").value("linear interpolation at (n - 1) p (type 7)");
  for (const auto& c : montecarlo_distribution_columns()) {
    j.key(c);
    write_distribution(j, r.distributions.at(c), c == "time_to_target"  ? "settled flights"
                                                 : c == "min_clearance" ? "flights with obstacles"
                                                                        : "all flights");
  }
  for (const auto& [rad, rpm] :
       {std::pair{"min_rotor_speed", "min_rpm"}, std::pair{"max_rotor_speed", "max_rpm"}}) {
    j.key(rpm);
    write_distribution(j, in_rpm(r.distributions.at(rad)), "all flights");
  }
  j.end_object();
}

std::string summary_json(const MonteCarloResult& r) {
  JsonWriter j;
  j.begin_object();
  j.key("study").value("montecarlo");
  j.key("version").value(VARP_VERSION);
  j.key("scenario");
  if (r.base.scenario.empty())
    j.null();
  else
    j.value(r.base.scenario);
  j.key("samples").value(r.samples.size());
  j.key("seed").value(r.options.seed);
  j.key("flight_seeds").value("sim.seed of flight i = derive_seed(seed, i)");
  j.key("success_rule").value(to_string(kMonteCarloSuccess));
  j.key("success_definition").value(success_definition(kMonteCarloSuccess));
  write_statistics(j, r);
  j.key("replay").value(montecarlo_replay_command(r.base, "SEED"));
  j.key("files").begin_array(true);
  for (const auto& f : montecarlo_files()) j.value(f);
  j.end_array();
  j.end_object();
  return j.str();
}

}  // namespace

const std::vector<std::string>& montecarlo_files() {
  static const std::vector<std::string> f{"samples.csv", "summary.json", "failures.csv", "config.ini", "manifest.json"};
  return f;
}

std::filesystem::path write_montecarlo(const MonteCarloResult& r, const engine::RunRecord& run,
                                       const std::filesystem::path& out) {
  OutputDir dir(out);
  write_file_atomic(dir.path() / "samples.csv", samples_csv(r));
  write_file_atomic(dir.path() / "summary.json", summary_json(r));
  write_file_atomic(dir.path() / "failures.csv", failures_csv(r));
  engine::write_run_files(dir.path(), run, r.base, montecarlo_files());
  dir.commit();
  return dir.final_path();
}

}  // namespace varp::studies
