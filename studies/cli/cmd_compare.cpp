// `varp compare`: flags -> CompareOptions, run_compare, write_compare, one line.
#include <iostream>

#include "command.hpp"
#include "commands.hpp"
#include "study_options.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/compare/compare.hpp"
#include "varp/studies/engine/output_dir.hpp"

namespace varp::cli {

namespace {

constexpr const char* kSynopsis =
    "--out DIR [--laws L,...] [--plant P] [--scenarios S,...] [--montecarlo N] [options]";
constexpr const char* kCompareAbout =
    "Fly a set of control laws over the scenario catalog (and optionally N random-initial-condition\n"
    "flights) on one plant and tabulate time to target, final distance, peak and integrated effort,\n"
    "max tilt, rotor saturation time, torque error and success. Each scenario takes its catalog\n"
    "configuration, then --config and the parameter flags. Writes DIR/compare.csv, DIR/compare.md,\n"
    "DIR/config.ini and DIR/manifest.json (with --trajectories also DIR/flights/<scenario>/<law>/).\n"
    "Parallel on --jobs threads and MPI ranks, resumable.";

void add_compare_options(po::options_description& opts) {
  opts.add_options()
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
}

/// The study options of the flags (checked by the library: check_compare_options).
studies::CompareOptions read_compare_options(const RunCommand& cmd, const CommonStudyOptions& common) {
  const po::variables_map& vm = cmd.vm();
  studies::CompareOptions o;
  if (vm.count("laws")) o.laws = text::split_list(vm["laws"].as<std::string>(), ',', true);
  if (vm.count("controller.plant")) o.plant = cmd.config().controller.plant;
  if (vm.count("plant")) o.plant = std::string(text::trim(vm["plant"].as<std::string>()));
  const std::string scenarios = vm.count("scenarios") ? vm["scenarios"].as<std::string>() : "all";
  if (text::trim(scenarios) == "none")
    o.scenarios.clear();
  else if (text::trim(scenarios) != "all")
    o.scenarios = text::split_list(scenarios, ',', true);
  o.montecarlo = vm["montecarlo"].as<std::size_t>();
  o.montecarlo_scenario = vm["montecarlo-scenario"].as<std::string>();
  o.seed = common.seed;
  o.trajectories = vm["trajectories"].as<bool>();
  o.overrides = [&vm](Config& c) { apply_overrides(c, vm); };
  return o;
}

void print_summary(const studies::CompareResult& r, const std::filesystem::path& out) {
  std::cout << "compare: " << text::count(r.options.laws.size(), "law") << " x " << text::count(r.flights.size(), "flight")
            << " on the " << r.options.plant << " plant, " << text::count(r.successes, "success", "successes") << "; " << r.evaluated << " flown, "
            << r.resumed << " resumed; wrote " << out.string() << "\n";
}

}  // namespace

int compare_command(const Args& args) {
  return guarded("compare", [&]() -> int {
    RunCommand cmd("compare", kSynopsis, kCompareAbout, ScenarioOption::not_offered);
    add_compare_options(cmd.own_options());
    add_common_options(cmd.own_options());
    if (!cmd.parse(args)) return exit_ok;
    const CommonStudyOptions common = read_common_options(cmd.vm());
    const std::filesystem::path out = cmd.require_out();
    const studies::CompareOptions o = read_compare_options(cmd, common);
    studies::check_compare_options(o);
    if (const std::string w = studies::compare_warning(o); !w.empty() && !cmd.quiet())
      std::cerr << "varp compare: warning: " << w << "\n";
    studies::validate_compare(o, studies::compare_flights(o));
    OutputDir::check(out);  // refuse a bad --out before any flight
    if (cmd.check_only()) return cmd.report_check();

    engine::Context ctx(common.jobs, !cmd.quiet());
    ctx.resume_in(out);
    const studies::CompareResult r = studies::run_compare(o, ctx);
    if (ctx.is_root()) {
      const std::filesystem::path written = studies::write_compare(r, cmd.run_record(), out);
      if (!cmd.quiet()) print_summary(r, written);
    }
    ctx.finish();
    return exit_ok;
  });
}

}  // namespace varp::cli
