// `varp montecarlo`: N flights of the base configuration with random initial conditions
// (init.random = true, the distribution of config.hpp / README "Assumptions"); flight i has
// sim.seed = derive_seed(--seed, i), so its initial state and its random impulses
// (disturbance.random_*, drawn in make_loop) are a pure function of the study seed and i.
//
// Success of a flight: status ok, settled (time_to_target set) and realizable. The study reports
// the success rate with its 95 % Wilson score interval, the distributions (min, quantiles 0.05,
// 0.25, 0.5, 0.75, 0.95, max, mean) of time to target (settled flights), peak effort, max tilt, min
// and max rotor speed (every flight), and lists the failures with a `varp simulate` command line
// that replays each one exactly.
//
// Outputs (--out DIR): samples.csv (one row per flight, index order), summary.json, failures.csv,
// config.ini (the base configuration, init.random = true), manifest.json (the only file with a
// timestamp). Numbers are written in the shortest round-trip form, so a replayed flight's
// summary.json shows the same digits. No flight writes anything (run_flight without a sink).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "catalog.hpp"
#include "cli.hpp"
#include "flight.hpp"
#include "output.hpp"
#include "params.hpp"
#include "simulate.hpp"
#include "studies.hpp"
#include "study.hpp"
#include "varp/random.hpp"

namespace varp {

namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;

constexpr double kZ95 = 1.959963984540054;  // the 0.975 quantile of the standard normal

/// samples.csv columns; `reason` (CSV-quoted, may contain commas) is always the last one.
const std::vector<std::string>& sample_columns() {
  static const std::vector<std::string> c{
      "index", "seed", "status", "success", "time_to_target", "first_arrival", "final_distance",
      "targets_reached", "max_tilt_deg", "peak_effort", "integrated_effort", "min_rotor_speed",
      "max_rotor_speed", "realizable", "unrealizable_time", "t_end", "init_tilt_deg",
      "init_omega", "init_speed", "reason"};
  return c;
}

/// The distributions reported in summary.json (column names of samples.csv).
const std::vector<std::string>& distribution_columns() {
  static const std::vector<std::string> c{"time_to_target", "peak_effort", "max_tilt_deg",
                                          "min_rotor_speed", "max_rotor_speed"};
  return c;
}

std::string num(double x) { return format_number(x); }
std::string num(const std::optional<double>& x) { return x ? format_number(*x) : std::string(); }

bool success(const Summary& s) {
  return s.status == FlightStatus::ok && s.time_to_target.has_value() && s.realizable;
}

/// One samples.csv row (no newline).
std::string sample_row(std::size_t index, std::uint64_t seed, const Summary& s) {
  const double tilt0 = inclination(so3::Exp(s.init_rotvec)) * 180.0 / so3::kPi;
  std::string r;
  r += std::to_string(index) + ',' + std::to_string(seed) + ',' + to_string(s.status) + ',';
  r += success(s) ? "1," : "0,";
  r += num(s.time_to_target) + ',' + num(s.first_arrival) + ',' + num(s.final_distance) + ',';
  r += std::to_string(s.targets_reached) + ',' + num(s.max_tilt_deg) + ',' + num(s.peak_effort) + ',';
  r += num(s.integrated_effort) + ',' + num(s.min_rotor_speed) + ',' + num(s.max_rotor_speed) + ',';
  r += s.realizable ? "1," : "0,";
  r += num(s.unrealizable_time) + ',' + num(s.t_end) + ',' + num(tilt0) + ',';
  r += num(s.init_omega.norm()) + ',' + num(s.init_v.norm()) + ',' + csv_quote(s.reason);
  return r;
}

/// A samples.csv row split into its fields (the last one, `reason`, kept as written).
std::vector<std::string> split_row(const std::string& row, std::size_t ncols) {
  std::vector<std::string> f;
  std::size_t pos = 0;
  while (f.size() + 1 < ncols) {
    const std::size_t c = row.find(',', pos);
    if (c == std::string::npos) throw std::runtime_error("montecarlo: malformed sample row '" + row + "'");
    f.push_back(row.substr(pos, c - pos));
    pos = c + 1;
  }
  f.push_back(row.substr(pos));
  return f;
}

std::optional<double> parse_cell(const std::string& s) {
  if (s.empty()) return std::nullopt;
  return std::strtod(s.c_str(), nullptr);
}

/// Quantile p of sorted data: linear interpolation between order statistics at h = (n - 1) p
/// (Hyndman and Fan type 7, the default of R and NumPy).
double quantile(const std::vector<double>& sorted, double p) {
  const double h = static_cast<double>(sorted.size() - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

/// Wilson score interval for k successes out of n at the normal quantile z.
std::pair<double, double> wilson(std::size_t k, std::size_t n, double z) {
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  // Exact ends at k = 0 and k = n (where centre and half agree mathematically).
  return {k == 0 ? 0.0 : std::max(0.0, centre - half), k == n ? 1.0 : std::min(1.0, centre + half)};
}

/// The `varp simulate` command that replays flight `seed`: the scenario, every parameter whose
/// value differs from the scenario's (the flags and --config file given), random initial
/// conditions and the flight's seed.
std::string replay_command(const Config& base, const std::string& seed) {
  Config ref;
  std::vector<std::string> argv{"varp", "simulate"};
  if (!base.scenario.empty()) {
    apply_scenario(ref, base.scenario);
    argv.push_back("--scenario=" + base.scenario);
  }
  for (const auto& p : param_table()) {
    if (p.name == "init.random" || p.name == "sim.seed") continue;
    const std::string v = p.get(base);
    if (v == p.get(ref)) continue;
    if (v.empty()) {  // an empty list: "--name=" is not accepted, "--name ''" is
      argv.push_back("--" + p.name);
      argv.push_back("");
    } else {
      argv.push_back("--" + p.name + "=" + v);
    }
  }
  argv.push_back("--init.random=true");
  argv.push_back("--sim.seed=" + seed);
  argv.push_back("--out");
  argv.push_back("replay");
  return cli::shell_join(argv);
}

void write_distribution(JsonWriter& j, std::vector<double> v, const char* population) {
  j.begin_object();
  j.key("over").value(population);
  j.key("count").value(v.size());
  if (v.empty()) {
    for (const char* k : {"min", "q05", "q25", "median", "q75", "q95", "max", "mean"}) j.key(k).null();
  } else {
    std::sort(v.begin(), v.end());
    double sum = 0.0;
    for (const double x : v) sum += x;
    j.key("min").value(v.front());
    j.key("q05").value(quantile(v, 0.05));
    j.key("q25").value(quantile(v, 0.25));
    j.key("median").value(quantile(v, 0.5));
    j.key("q75").value(quantile(v, 0.75));
    j.key("q95").value(quantile(v, 0.95));
    j.key("max").value(v.back());
    j.key("mean").value(sum / static_cast<double>(v.size()));
  }
  j.end_object();
}

std::string g4(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

}  // namespace

int run_montecarlo(const std::vector<std::string>& args) {
  return cli::guarded("montecarlo", [&]() -> int {
    cli::RunCommand cmd(
        "montecarlo", "--out DIR [--samples N] [--seed S] [--jobs N] [options]",
        "Fly N flights of the base configuration (defaults, --scenario, --config, parameter flags)\n"
        "with random initial conditions (init.random = true; flight i has sim.seed =\n"
        "derive_seed(S, i)) and optional random impulses (--disturbance.random_count=K, ...).\n"
        "Success = status ok, settled (time_to_target set) and realizable. Writes DIR/samples.csv\n"
        "(one row per flight), DIR/summary.json (success rate with its 95% Wilson interval,\n"
        "distributions), DIR/failures.csv (with replay commands), DIR/config.ini, DIR/manifest.json.\n"
        "Parallel on --jobs threads and MPI ranks (mpirun -np K varp montecarlo ...), with the same\n"
        "results for any count; an interrupted run resumes from DIR.partial when rerun.");
    study::add_common_options(cmd.own_options(), 1000);
    if (!cmd.parse(args)) return cli::exit_ok;
    const po::variables_map& vm = cmd.vm();
    const study::CommonStudyOptions common = study::read_common_options(vm);
    const std::size_t n = study::read_samples(vm);
    const fs::path out = cmd.require_out();
    Config base = cmd.config();
    validate(base);
    // Random initial conditions around a start that is the target, at rest, measure nothing but a
    // hover: refuse the default origin-to-origin flight.
    if (const std::string why = trivial_flight_reason(base); !why.empty())
      throw ConfigError("the base configuration measures nothing: " + why);
    base.init.random = true;
    OutputDir::check(out);  // refuse a bad --out before any flight

    const std::string fingerprint = "varp montecarlo 1\nsamples = " + std::to_string(n) +
                                    "\nseed = " + std::to_string(common.seed) + "\n" + to_ini(base);
    study::Evaluator ev("montecarlo", out, fingerprint, common.jobs, !cmd.quiet());
    const std::uint64_t study_seed = common.seed;
    const std::vector<std::string> rows = ev.run("samples", n, [&](std::size_t i) {
      Config c = base;
      c.sim.seed = derive_seed(study_seed, i);
      return sample_row(i, c.sim.seed, run_flight(c));
    });

    // Statistics from the rows (resumed rows are text: the same numbers either way).
    const auto& cols = sample_columns();
    const auto col = [&](const std::string& name) {
      return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
    };
    std::map<std::string, std::vector<double>> dist;
    std::map<std::string, std::size_t> by_status;
    for (const char* s : {"ok", "diverged", "undefined_state", "integrator_failure"}) by_status[s] = 0;
    std::size_t successes = 0, settled = 0, realizable = 0;
    std::string failures_csv =
        "index,seed,status,settled,realizable,time_to_target,final_distance,reason,replay\n";
    std::size_t failures = 0;
    for (const std::string& row : rows) {
      const auto f = split_row(row, cols.size());
      ++by_status[f[col("status")]];
      const bool ok = f[col("success")] == "1";
      const bool is_settled = !f[col("time_to_target")].empty();
      const bool is_realizable = f[col("realizable")] == "1";
      successes += ok;
      settled += is_settled;
      realizable += is_realizable;
      for (const auto& d : distribution_columns())
        if (const auto x = parse_cell(f[col(d)])) dist[d].push_back(*x);
      if (!ok) {
        ++failures;
        failures_csv += f[col("index")] + ',' + f[col("seed")] + ',' + f[col("status")] + ',' +
                        (is_settled ? "1," : "0,") + (is_realizable ? "1," : "0,") +
                        f[col("time_to_target")] + ',' + f[col("final_distance")] + ',' +
                        f[col("reason")] + ',' + csv_quote(replay_command(base, f[col("seed")])) + '\n';
      }
    }
    const double rate = static_cast<double>(successes) / static_cast<double>(n);
    const auto [lo, hi] = wilson(successes, n, kZ95);

    if (study::is_root()) {
      std::string samples_csv;
      for (const auto& c : cols) samples_csv += (samples_csv.empty() ? "" : ",") + c;
      samples_csv += '\n';
      for (const auto& r : rows) samples_csv += r + '\n';

      JsonWriter j;
      j.begin_object();
      j.key("study").value("montecarlo");
      j.key("version").value(VARP_VERSION);
      j.key("scenario");
      if (base.scenario.empty()) j.null(); else j.value(base.scenario);
      j.key("samples").value(n);
      j.key("seed").value(study_seed);
      j.key("flight_seeds").value("sim.seed of flight i = derive_seed(seed, i)");
      j.key("success_definition").value("status ok, time_to_target set (settled) and realizable");
      j.key("successes").value(successes);
      j.key("failures").value(failures);
      j.key("success_rate").value(rate);
      j.key("confidence_interval").begin_object();
      j.key("method").value("wilson");
      j.key("level").value(0.95);
      j.key("z").value(kZ95);
      j.key("lower").value(lo);
      j.key("upper").value(hi);
      j.end_object();
      j.key("status").begin_object();
      for (const auto& [s, k] : by_status) j.key(s).value(k);
      j.end_object();
      j.key("settled").value(settled);
      j.key("realizable").value(realizable);
      j.key("distributions").begin_object();
      j.key("quantile_method").value("linear interpolation at (n - 1) p (type 7)");
      for (const auto& d : distribution_columns()) {
        j.key(d);
        write_distribution(j, dist[d], d == "time_to_target" ? "settled flights" : "all flights");
      }
      j.end_object();
      j.key("replay").value(replay_command(base, "SEED"));
      j.key("files").begin_array(true);
      for (const char* f : {"samples.csv", "summary.json", "failures.csv", "config.ini", "manifest.json"})
        j.value(f);
      j.end_array();
      j.end_object();

      OutputDir dir(out);
      write_file_atomic(dir.path() / "samples.csv", samples_csv);
      write_file_atomic(dir.path() / "summary.json", j.str());
      write_file_atomic(dir.path() / "failures.csv", failures_csv);
      write_file_atomic(dir.path() / "config.ini", to_ini(base));
      const auto cf = cmd.config_file();
      write_file_atomic(dir.path() / "manifest.json",
                        manifest_json("montecarlo", base,
                                      {"samples.csv", "summary.json", "failures.csv", "config.ini",
                                       "manifest.json"},
                                      cf ? cf->string() : std::string()));
      dir.commit();
      if (!cmd.quiet())
        std::cout << "montecarlo: " << n << " flights, " << successes << " successes: success rate "
                  << g4(rate) << " (95% Wilson interval [" << g4(lo) << ", " << g4(hi) << "]); "
                  << ev.evaluated() << " flown, " << ev.resumed() << " resumed; wrote "
                  << dir.final_path().string() << "\n";
    }
    ev.finish();
    return cli::exit_ok;
  });
}

}  // namespace varp
