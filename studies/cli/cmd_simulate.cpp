// `varp simulate` (one flight and its files) and `varp scenarios` (the catalog).
#include <algorithm>
#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "commands.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/studies/engine/run_record.hpp"
#include "varp/sim/number_text.hpp"

namespace varp::cli {

namespace fs = std::filesystem;

namespace {

std::string seconds_or_never(const std::optional<double>& x) { return x ? text_number(*x, 4) + " s" : "never"; }

}  // namespace

int simulate_command(const std::vector<std::string>& args) {
  return cli::guarded("simulate", [&]() -> int {
    cli::RunCommand cmd("simulate", "--out DIR [options]",
                        "Fly one flight (controller.law on controller.plant) and write DIR/trajectory.csv, "
                        "DIR/summary.json,\nDIR/config.ini (the effective configuration, accepted by "
                        "--config) and DIR/manifest.json.\nExit status: 0 ok, 1 failure, 2 usage or "
                        "configuration error, 3 the flight stopped (diverged or\nundefined state; the "
                        "files are written).");
    if (!cmd.parse(args)) return cli::exit_ok;
    const Config& cfg = cmd.config();
    const fs::path out = cmd.require_out();
    validate(cfg);
    // An undisturbed flight from its target never moves: "ok, final distance 0" would be a result
    // about nothing.
    if (const std::string why = trivial_flight_reason(cfg); !why.empty())
      throw ConfigError("the configuration measures nothing: " + why);
    OutputDir::check(out);
    if (cmd.check_only()) return cmd.report_check();

    OutputDir dir(out);
    const Summary s = engine::write_flight(dir.path(), cfg, cmd.run_record());
    dir.commit();

    if (!cmd.quiet()) {
      std::cout << to_string(s.status) << ": t_end " << text_number(s.t_end, 4) << " s, final distance "
                << text_number(s.final_distance, 4) << " m, time to target " << seconds_or_never(s.time_to_target)
                << ", max tilt " << text_number(s.max_tilt_deg, 4) << " deg, realizable "
                << (s.realizable ? "yes" : "no");
      if (cfg.wind.active() && s.station_keeping)
        std::cout << ", station keeping from " << text_number(s.station_keeping->from_s, 4) << " s: mean "
                  << text_number(s.station_keeping->mean_m, 4) << " m, max "
                  << text_number(s.station_keeping->max_m, 4) << " m";
      else if (cfg.wind.active())
        std::cout << ", station keeping: never arrived";
      std::cout << "; wrote " << dir.final_path().string() << "\n";
    }
    if (s.status != FlightStatus::ok) {
      cli::print_error("simulate", "flight stopped at t=" + text_number(s.t_end, 4) + " s: " + s.reason);
      return cli::exit_flight_stopped;
    }
    return cli::exit_ok;
  });
}

int scenarios_command(const std::vector<std::string>& args) {
  return cli::guarded("scenarios", [&]() -> int {
    namespace po = boost::program_options;
    po::options_description opts("Options");
    opts.add_options()("help,h", "print this help and exit");
    const po::parsed_options parsed = po::command_line_parser(args).options(opts).run();
    for (const auto& o : parsed.options)
      if (o.position_key != -1 && !o.value.empty())
        throw cli::UsageError("unexpected argument '" + o.value.front() + "'");
    po::variables_map vm;
    po::store(parsed, vm);
    if (vm.count("help")) {
      std::cout << "usage: varp scenarios\n\nList the scenario catalog (name, figure of the paper, "
                   "description); use a name with --scenario.\n\n"
                << opts;
      return cli::exit_ok;
    }
    // The paper's catalog, then the obstacle scenarios (figure column "obstacles").
    std::vector<Scenario> all = scenario_catalog();
    all.insert(all.end(), obstacle_catalog().begin(), obstacle_catalog().end());
    std::size_t wn = 0, wf = 0;
    for (const auto& e : all) {
      wn = std::max(wn, e.name.size());
      wf = std::max(wf, e.figure.size());
    }
    for (const auto& e : all)
      std::cout << e.name << std::string(wn - e.name.size() + 2, ' ') << e.figure
                << std::string(wf - e.figure.size() + 2, ' ') << e.description << '\n';
    return cli::exit_ok;
  });
}

}  // namespace varp::cli
