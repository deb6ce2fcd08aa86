// `varp compare`: a set of control laws (controller.law) flown over the scenario catalog, and
// optionally a Monte Carlo set of random-initial-condition flights, on one plant, in one table.
//
// Flights: every scenario of --scenarios (default: the whole catalog), each with its catalog
// configuration and then the configuration options on top (--config, --section.key flags, as
// `varp simulate --scenario`), and with --montecarlo N, N flights of --montecarlo-scenario
// (default horizontal) with init.random = true and sim.seed = derive_seed(--seed, i). Each flight
// is flown by every law of --laws (default: all four) on --plant (default rotors; the flag
// --controller.plant is used if --plant is not given): item k = law (k / F) x flight (k % F).
// Success: status ok and settled on the final target (met_target); on the ideal plant the
// allocated rotor speeds must also have stayed realizable (they do not act there).
//
// Outputs (--out DIR): compare.csv (one row per law x flight, in that order), compare.md (per law:
// successes and medians; time to target per flight and law), config.ini (the base configuration:
// defaults, --config and flags, with the plant), manifest.json; with --trajectories also
// flights/<scenario>/<law>/ for every catalog scenario (not the random flights), the files of
// `varp simulate` (trajectory.csv, summary.json, config.ini, manifest.json), flown again after
// the table by rank 0 (the same flights: each summary equals its compare.csv row). Parallel and resumable through
// engine::Evaluator (--jobs, MPI), with the same results for any thread or rank count.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/studies/cli/command.hpp"
#include "varp/studies/cli/commands.hpp"
#include "varp/sim/flight.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/summary_json.hpp"
#include "varp/sim/trajectory_csv.hpp"
#include "varp/studies/engine/run_record.hpp"
#include "varp/studies/cli/study_options.hpp"
#include "varp/studies/engine/parallel.hpp"
#include "varp/sim/text.hpp"
#include "varp/model/random.hpp"

namespace varp {

namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;

using text::trim;
std::vector<std::string> split_list(const std::string& t) { return text::split_list(t, ',', true); }
std::string joined(const std::vector<std::string>& v, const char* sep = ", ") { return text::join(v, sep); }

std::string num(double x) { return format_number(x); }
std::string num(const std::optional<double>& x) { return x ? format_number(*x) : std::string(); }

std::string g4(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

/// One flight of the comparison (law-independent).
struct Flight {
  std::string name;      // scenario name, or "<scenario>/mc<i>"
  std::string scenario;  // catalog entry it starts from
  Config cfg;            // without the law
};

/// compare.csv columns; `reason` (CSV-quoted) is the last one.
const std::vector<std::string>& columns() {
  static const std::vector<std::string> c{
      "law", "flight", "scenario", "seed", "status", "success", "met_target", "time_to_target",
      "final_distance", "peak_effort", "integrated_effort", "max_tilt_deg", "saturation_time",
      "saturation_time_1", "saturation_time_2", "saturation_time_3", "saturation_time_4",
      "max_torque_error", "max_thrust_error", "realizable", "t_end", "reason"};
  return c;
}

bool success(const Summary& s, const std::string& plant) {
  return s.met_target() && (plant != "ideal" || s.realizable);
}

std::string row_of(const std::string& law, const Flight& f, const Summary& s, const std::string& plant) {
  std::string r = law + ',' + f.name + ',' + f.scenario + ',' + std::to_string(f.cfg.sim.seed) + ',' +
                  to_string(s.status) + ',' + (success(s, plant) ? "1," : "0,") +
                  (s.met_target() ? "1," : "0,") + num(s.time_to_target) + ',' + num(s.final_distance) + ',' +
                  num(s.peak_effort) + ',' + num(s.integrated_effort) + ',' + num(s.max_tilt_deg) + ',' +
                  num(s.max_saturation_time()) + ',';
  for (const double t : s.saturation_time) r += num(t) + ',';
  r += num(s.max_torque_error) + ',' + num(s.max_thrust_error) + ',' + (s.realizable ? "1," : "0,") +
       num(s.t_end) + ',' + csv_quote(s.reason);
  return r;
}

/// A compare.csv row split into its fields (the last one, `reason`, kept as written).
std::vector<std::string> split_row(const std::string& row) {
  const std::size_t n = columns().size();
  std::vector<std::string> f;
  std::size_t pos = 0;
  while (f.size() + 1 < n) {
    const std::size_t c = row.find(',', pos);
    if (c == std::string::npos) throw std::runtime_error("compare: malformed row '" + row + "'");
    f.push_back(row.substr(pos, c - pos));
    pos = c + 1;
  }
  f.push_back(row.substr(pos));
  return f;
}

std::size_t col(const std::string& name) {
  const auto& c = columns();
  return static_cast<std::size_t>(std::find(c.begin(), c.end(), name) - c.begin());
}

std::optional<double> median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string cell(const std::optional<double>& x) { return x ? g4(*x) : std::string("-"); }

std::string plant_description(const Config& c) {
  const VehicleParams& v = c.vehicle;
  std::string s = c.controller.plant;
  if (c.controller.plant == "rotors")
    s += " (band [" + g4(v.w_min) + ", " + g4(v.w_max) + "] rad/s, " +
         (v.motor_tau > 0.0 ? "motor_tau " + g4(v.motor_tau) + " s" : std::string("instantaneous motors")) +
         ", rotor_spin " + (v.rotor_spin == RotorSpin::paper ? "paper" : "physical") + ")";
  return s;
}

std::string markdown(const std::vector<std::string>& laws, const std::vector<Flight>& flights,
                     const std::vector<std::string>& rows, const Config& base, std::size_t n_mc) {
  const std::size_t F = flights.size();
  std::string md = "# varp compare\n\n";
  md += "Plant: " + plant_description(base) + ". " + std::to_string(F) + " flights per law (" +
        std::to_string(F - n_mc) + " catalog scenarios" +
        (n_mc ? ", " + std::to_string(n_mc) + " random-initial-condition flights" : std::string()) + ").\n";
  md += "Success: status ok and settled within sim.arrive_tol of the final target";
  md += base.controller.plant == "ideal" ? ", with realizable rotor speeds.\n" : ".\n";
  md += "Medians over every flight of the law, except time to target: over the settled flights.\n\n";
  md += "| law | success | time to target (s) | final distance (m) | peak effort (rad/s^2) | "
        "integrated effort (rad/s) | max tilt (deg) | saturation time (s) | max torque error (N m) |\n";
  md += "|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t l = 0; l < laws.size(); ++l) {
    std::size_t ok = 0;
    std::vector<double> ttt, dist, peak, integ, tilt, sat, terr;
    for (std::size_t k = 0; k < F; ++k) {
      const auto f = split_row(rows[l * F + k]);
      ok += f[col("success")] == "1";
      const auto add = [&](std::vector<double>& v, const char* name) {
        if (!f[col(name)].empty()) v.push_back(std::strtod(f[col(name)].c_str(), nullptr));
      };
      add(ttt, "time_to_target");
      add(dist, "final_distance");
      add(peak, "peak_effort");
      add(integ, "integrated_effort");
      add(tilt, "max_tilt_deg");
      add(sat, "saturation_time");
      add(terr, "max_torque_error");
    }
    md += "| " + laws[l] + " | " + std::to_string(ok) + "/" + std::to_string(F) + " | " + cell(median(ttt)) +
          " | " + cell(median(dist)) + " | " + cell(median(peak)) + " | " + cell(median(integ)) + " | " +
          cell(median(tilt)) + " | " + cell(median(sat)) + " | " + cell(median(terr)) + " |\n";
  }
  md += "\n## Time to target (s) per flight\n\n\"-\": not settled by sim.tf; a stopped flight shows "
        "its status.\n\n| flight |";
  for (const auto& l : laws) md += " " + l + " |";
  md += "\n|---|";
  for (std::size_t l = 0; l < laws.size(); ++l) md += "---|";
  md += "\n";
  for (std::size_t k = 0; k < F; ++k) {
    md += "| " + flights[k].name + " |";
    for (std::size_t l = 0; l < laws.size(); ++l) {
      const auto f = split_row(rows[l * F + k]);
      std::string c;
      if (f[col("status")] != "ok")
        c = f[col("status")];
      else if (f[col("time_to_target")].empty())
        c = "-";
      else
        c = g4(std::strtod(f[col("time_to_target")].c_str(), nullptr));
      md += " " + c + " |";
    }
    md += "\n";
  }
  return md;
}

}  // namespace

namespace cli {

int compare_command(const std::vector<std::string>& args) {
  return cli::guarded("compare", [&]() -> int {
    cli::RunCommand cmd(
        "compare", "--out DIR [--laws L,...] [--plant P] [--scenarios S,...] [--montecarlo N] [options]",
        "Fly a set of control laws over the scenario catalog (and optionally N random-initial-condition\n"
        "flights) on one plant and tabulate time to target, final distance, peak and integrated effort,\n"
        "max tilt, rotor saturation time, torque error and success. Each scenario takes its catalog\n"
        "configuration, then --config and the parameter flags. Writes DIR/compare.csv, DIR/compare.md,\n"
        "DIR/config.ini and DIR/manifest.json (with --trajectories also DIR/flights/<scenario>/<law>/).\n"
        "Parallel on --jobs threads and MPI ranks, resumable.");
    cmd.own_options().add_options()
        ("laws", po::value<std::string>()->value_name("L,..."),
         "comma-separated control laws (default: all of controller.law's)")
        ("plant", po::value<std::string>()->value_name("P"),
         "ideal | rotors (default: rotors, or --controller.plant if that is given)")
        ("scenarios", po::value<std::string>()->value_name("S,..."),
         "comma-separated catalog scenarios, 'all' (the default) or 'none'")
        ("montecarlo", po::value<std::size_t>()->default_value(0)->value_name("N"),
         "also N random-initial-condition flights (seeds derive_seed(--seed, i))")
        ("montecarlo-scenario", po::value<std::string>()->default_value("horizontal")->value_name("S"),
         "catalog scenario the random-initial-condition flights start from")
        ("trajectories", po::bool_switch()->default_value(false),
         "also write DIR/flights/<scenario>/<law>/ (as varp simulate) for the catalog scenarios");
    cli::add_common_options(cmd.own_options());
    if (!cmd.parse(args)) return cli::exit_ok;
    const po::variables_map& vm = cmd.vm();
    if (vm.count("scenario"))
      throw ConfigError("--scenario: not used by compare (use --scenarios and --montecarlo-scenario)");
    const cli::CommonStudyOptions common = cli::read_common_options(vm);
    const fs::path out = cmd.require_out();

    std::vector<std::string> laws = law_names();
    if (vm.count("laws")) {
      laws = split_list(vm["laws"].as<std::string>());
      if (laws.empty()) throw ConfigError("--laws: no law given (valid: " + joined(law_names()) + ")");
      for (const auto& l : laws)
        if (std::find(law_names().begin(), law_names().end(), l) == law_names().end())
          throw ConfigError("--laws: unknown control law '" + l + "' (valid: " + joined(law_names()) + ")");
    }
    std::string plant = vm.count("controller.plant") ? cmd.config().controller.plant : "rotors";
    if (vm.count("plant")) plant = std::string(trim(vm["plant"].as<std::string>()));
    if (std::find(plant_names().begin(), plant_names().end(), plant) == plant_names().end())
      throw ConfigError("--plant: unknown plant '" + plant + "' (valid: " + joined(plant_names()) + ")");

    std::vector<std::string> scenarios;
    const std::string stext = vm.count("scenarios") ? vm["scenarios"].as<std::string>() : "all";
    if (trim(stext) == "all") {
      for (const auto& s : scenario_catalog()) scenarios.push_back(s.name);
    } else if (trim(stext) != "none") {
      scenarios = split_list(stext);
    }
    const std::size_t n_mc = vm["montecarlo"].as<std::size_t>();
    if (n_mc > 1000000) throw ConfigError("--montecarlo: at most 1000000 flights");
    const std::string mc_scenario = vm["montecarlo-scenario"].as<std::string>();

    // The flights, law-independent; each validated with every law.
    const auto scenario_config = [&](const std::string& name, const char* opt) {
      Config c = cli::scenario_with_overrides(name, vm, opt);
      c.controller.plant = plant;
      return c;
    };
    if (plant == "rotors" && cmd.config().vehicle.motor_tau > 0.0 &&
        cmd.config().vehicle.rotor_spin == RotorSpin::paper && !cmd.quiet())
      std::cerr << "varp compare: warning: rotors plant with motor lag and vehicle.rotor_spin=paper: eq. (26)'s "
                   "spin signs make yaw unstable at hover for every law (README \"Plants and control laws\"); "
                   "--vehicle.rotor_spin=physical is the physical convention\n";
    std::vector<Flight> flights;
    for (const auto& s : scenarios) flights.push_back({s, s, scenario_config(s, "--scenarios")});
    if (n_mc > 0) {
      const Config mc = scenario_config(mc_scenario, "--montecarlo-scenario");
      for (std::size_t i = 0; i < n_mc; ++i) {
        Flight f{mc_scenario + "/mc" + std::to_string(i), mc_scenario, mc};
        f.cfg.init.random = true;
        f.cfg.sim.seed = derive_seed(common.seed, i);
        flights.push_back(std::move(f));
      }
    }
    if (flights.empty()) throw ConfigError("--scenarios: no flight to fly (none, and --montecarlo 0)");
    for (const auto& l : laws)
      for (const auto& f : flights) {
        Config c = f.cfg;
        c.controller.law = l;
        validate(c);
      }
    OutputDir::check(out);  // refuse a bad --out before any flight

    Config base;
    cli::apply_overrides(base, vm);
    base.controller.plant = plant;
    std::string fingerprint = "varp compare 1\nlaws = " + joined(laws, ",") + "\nplant = " + plant +
                              "\nscenarios = " + joined(scenarios, ",") + "\nmontecarlo = " +
                              std::to_string(n_mc) + "\nmontecarlo_scenario = " + mc_scenario +
                              "\nseed = " + std::to_string(common.seed) + "\n";
    for (const auto& f : flights)
      if (f.name == f.scenario) fingerprint += "[flight " + f.name + "]\n" + to_ini(f.cfg);
    if (n_mc > 0) fingerprint += "[montecarlo]\n" + to_ini(flights.back().cfg);

    const std::size_t F = flights.size();
    engine::Evaluator ev("compare", out, fingerprint, common.jobs, !cmd.quiet());
    const std::vector<std::string> rows = ev.run("flights", laws.size() * F, [&](std::size_t k) {
      const std::string& law = laws[k / F];
      const Flight& f = flights[k % F];
      Config c = f.cfg;
      c.controller.law = law;
      return row_of(law, f, run_flight(c), plant);
    });

    if (engine::is_root()) {
      std::string csv = joined(columns(), ",") + "\n";
      for (const auto& r : rows) csv += r + "\n";
      const std::string md = markdown(laws, flights, rows, base, n_mc);
      OutputDir dir(out);
      std::vector<std::string> files{"compare.csv", "compare.md", "config.ini", "manifest.json"};
      if (vm["trajectories"].as<bool>()) {
        files.push_back("flights/");
        for (const auto& law : laws)
          for (const auto& f : flights) {
            if (f.name != f.scenario) continue;  // the random-initial-condition flights: table only
            Config c = f.cfg;
            c.controller.law = law;
            engine::write_flight(dir.path() / "flights" / f.name / law, c, engine::RunRecord{"compare", cli::invocation(), ""});
          }
      }
      write_file_atomic(dir.path() / "compare.csv", csv);
      write_file_atomic(dir.path() / "compare.md", md);
      write_file_atomic(dir.path() / "config.ini", to_ini(base));
      const auto cf = cmd.config_file();
      write_file_atomic(dir.path() / "manifest.json",
                        engine::manifest_json(cmd.run_record(), base, files));
      dir.commit();
      if (!cmd.quiet()) {
        std::size_t ok = 0;
        for (const auto& r : rows) ok += split_row(r)[col("success")] == "1";
        std::cout << "compare: " << laws.size() << " laws x " << F << " flights on the " << plant
                  << " plant, " << ok << " successes; " << ev.evaluated() << " flown, " << ev.resumed()
                  << " resumed; wrote " << dir.final_path().string() << "\n";
      }
    }
    ev.finish();
    return cli::exit_ok;
  });
}

}  // namespace cli

}  // namespace varp
