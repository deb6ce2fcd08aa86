// `varp optimize`: flags -> OptimizeOptions, run_optimize, write_optimize, one line.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <tuple>
#include <utility>

#include "command.hpp"
#include "commands.hpp"
#include "study_options.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/studies/optimize/optimize.hpp"
#include "varp/sim/number_text.hpp"

namespace varp::cli {

namespace {

constexpr const char* kOptimizeAbout =
    "Search controller parameters (default: the VARP gains of controller.law) with NLopt for the\n"
    "least w_t * time + w_e * integrated effort over a scenario set (catalog scenarios and random-\n"
    "initial-condition flights with fixed seeds), subject to every allocated rotor speed staying in\n"
    "[vehicle.w_min, vehicle.w_max], w^2 >= 0, R33 > 0, no stopped flight and optionally a tilt\n"
    "bound. The start is the base configuration (defaults, --config, parameter flags). Writes\n"
    "DIR/history.csv, best.ini, best_config.ini (the complete configuration: `varp simulate --config\n"
    "DIR/best_config.ini --scenario X` replays the search's flight X), best_flights.csv,\n"
    "validation.csv, validation.md, optimize.md, summary.json, config.ini, manifest.json (and\n"
    "pareto.csv with --pareto K, mismatches.csv and robust.csv with --robust K); optimize.md and\n"
    "summary.json also hold the objective's local sensitivities at the best point (--sensitivities).\n"
    "README \"Optimisation\".";

void add_search_options(po::options_description& d) {
  d.add_options()
      ("params", po::value<std::string>()->value_name("P[=LO:HI],..."),
       "decision variables (numeric parameters) with optional bounds; default: the gains of "
       "controller.law with the bounds of README \"Optimisation\"")
      ("linear", po::value<std::string>()->default_value("")->value_name("P,..."),
       "variables searched on a linear scale (default: log scale where LO > 0)")
      ("scenarios", po::value<std::string>()->default_value("all")->value_name("S,..."),
       "catalog scenarios of the set: a comma-separated list, 'all' or 'none'")
      ("random", po::value<std::size_t>()->default_value(0)->value_name("N"),
       "also N random-initial-condition flights (seeds derive_seed(--seed, i))")
      ("random-scenario", po::value<std::string>()->default_value("horizontal")->value_name("S"),
       "catalog scenario the random flights (search and validation) start from")
      ("validate", po::value<std::size_t>()->default_value(20)->value_name("N"),
       "held-out random flights to validate start and best on (seeds derive_seed(--seed, 1000000 + i))")
      ("algorithm", po::value<std::string>()->default_value("GN_ISRES+LN_COBYLA")->value_name("A"),
       ("NLopt algorithm: " + studies::algorithm_list()).c_str())
      ("budget", po::value<long long>()->default_value(300)->value_name("N"),
       "evaluations of the scenario set (search and polish)")
      ("max-time", po::value<double>()->default_value(0.0)->value_name("S"),
       "wall-clock limit of the search in seconds (0 = none; a run stopped by it is not reproducible)")
      ("population", po::value<std::size_t>()->default_value(0)->value_name("N"),
       "GN_ISRES population (0 = NLopt's default, 20 (n + 1))");
}

void add_objective_options(po::options_description& d) {
  d.add_options()
      ("w-time", po::value<double>()->default_value(1.0)->value_name("W"), "weight w_t of the time measure (1/s)")
      ("w-effort", po::value<double>()->default_value(10.0)->value_name("W"),
       "weight w_e of the integrated effort (s/rad)")
      ("aggregate", po::value<std::string>()->default_value("mean")->value_name("A"),
       "mean | worst: how flights combine into the objective")
      ("time-measure", po::value<std::string>()->default_value("settling")->value_name("M"),
       "settling (time to target, with the miss penalty) | itae (int t |q_t - q| dt, smooth)")
      ("max-tilt", po::value<double>()->value_name("DEG"), "also constrain the tilt to at most DEG degrees")
      ("min-clearance", po::value<double>()->value_name("M"),
       "also constrain the worst clearance to the obstacles over the flights to at least M metres "
       "(c_clearance; a collision counts with its negative penetration)")
      ("pareto", po::value<std::size_t>()->default_value(0)->value_name("K"),
       "K epsilon-constraint levels of the effort (time against effort) into pareto.csv")
      ("pareto-range", po::value<std::string>()->default_value("0.5:1.5")->value_name("LO:HI"),
       "effort bounds of the levels, as multiples of the best point's effort")
      ("pareto-budget", po::value<long long>()->default_value(60)->value_name("N"),
       "evaluations per Pareto level (LN_COBYLA from the best point)")
      ("sensitivities", po::value<std::string>()->default_value("auto")->value_name("M"),
       "auto | on | off: the objective's normalised gradient and Hessian (with its eigenvectors) at the "
       "best point, into optimize.md and summary.json; they cost 2 n^2 + 1 more evaluations for n "
       "variables (6 gains: 73, 4: 33), outside --budget and history.csv; auto: on when that is at most "
       "--budget")
      ("sensitivity-step",
       po::value<double>()
           ->default_value(studies::kSensitivityStep, format_number(studies::kSensitivityStep))
           ->value_name("H"),
       "their central-difference step, in ln p for a log-scaled variable (0.03: about 3 %) and in units "
       "of the range for a linear one");
}

void add_robust_options(po::options_description& d) {
  d.add_options()
      ("robust", po::value<long long>()->value_name("K"),
       "robust gains: minimise the worst case (or --robust-quantile) over K seeded model mismatches "
       "(seeds derive_seed(--seed, 2000000 + k)). Every evaluation flies every flight under every "
       "mismatch, K times the cost of a nominal one; a nominal search with the same --budget runs first "
       "(1/K of that), and both optima are compared on the held-out flights under K held-out mismatches")
      ("robust-quantile", po::value<double>()->default_value(1.0)->value_name("Q"),
       "robust: the quantile in (0, 1] of the per-mismatch objectives to minimise (1 = the worst)")
      ("mass-mismatch", po::value<double>()->default_value(0.10, "0.1")->value_name("F"),
       "robust: vehicle.mass drawn in model.mass (1 +- F)")
      ("inertia-mismatch", po::value<double>()->default_value(0.20, "0.2")->value_name("F"),
       "robust: each of vehicle.Jx, Jy, Jz drawn in model.J (1 +- F)")
      ("motor-tau-range", po::value<std::string>()->default_value("0.025:0.1")->value_name("LO:HI"),
       "robust: vehicle.motor_tau drawn in [LO, HI] s (the rotors plant's motors; no effect on "
       "the ideal plant)");
}

std::string trimmed(const po::variables_map& vm, const char* name) {
  return std::string(text::trim(vm[name].as<std::string>()));
}

// The readers check each option as soon as it is read, in the order of the options' groups (the
// search, the objective, the Pareto levels, the flights), with the library's checks: the first
// error reported does not depend on how the checks are split between the parser and the library.

studies::SearchOptions read_search(const po::variables_map& vm) {
  studies::SearchOptions o;
  o.algorithm = trimmed(vm, "algorithm");
  studies::check_algorithm(o.algorithm);
  const long long budget = vm["budget"].as<long long>();
  if (budget < 1) throw ConfigError("--budget: must be at least 1 evaluation, got " + std::to_string(budget));
  o.budget = static_cast<std::size_t>(budget);
  o.max_time = vm["max-time"].as<double>();
  o.population = vm["population"].as<std::size_t>();
  studies::check_search_options(o);
  return o;
}

studies::ObjectiveSpec read_objective(const po::variables_map& vm) {
  studies::ObjectiveSpec o;
  o.w_t = vm["w-time"].as<double>();
  o.w_e = vm["w-effort"].as<double>();
  studies::check_objective(o);  // the weights (no tilt bound yet)
  const std::string aggregate = trimmed(vm, "aggregate");
  if (aggregate != "mean" && aggregate != "worst")
    throw ConfigError("--aggregate: expected mean or worst, got '" + aggregate + "'");
  o.aggregate = aggregate == "worst" ? studies::Aggregate::worst : studies::Aggregate::mean;
  const std::string measure = trimmed(vm, "time-measure");
  if (measure != "settling" && measure != "itae")
    throw ConfigError("--time-measure: expected settling or itae, got '" + measure + "'");
  o.measure = measure == "itae" ? studies::TimeMeasure::itae : studies::TimeMeasure::settling;
  if (vm.count("max-tilt")) o.max_tilt = vm["max-tilt"].as<double>();
  if (vm.count("min-clearance")) o.min_clearance = vm["min-clearance"].as<double>();
  studies::check_objective(o);
  return o;
}

studies::ParetoOptions read_pareto(const po::variables_map& vm) {
  studies::ParetoOptions o;
  o.levels = vm["pareto"].as<std::size_t>();
  // Below 1: refused by check_pareto with Pareto levels, unused without them.
  o.budget = static_cast<std::size_t>(std::max(0LL, vm["pareto-budget"].as<long long>()));
  studies::check_pareto(o);  // the levels and their budget (the default range)
  const std::string r = vm["pareto-range"].as<std::string>();
  const std::size_t colon = r.find(':');
  if (colon == std::string::npos) throw ConfigError("--pareto-range: expected LO:HI, got '" + r + "'");
  o.lo = studies::parse_option_number(r.substr(0, colon), "--pareto-range");
  o.hi = studies::parse_option_number(r.substr(colon + 1), "--pareto-range");
  // The text as given (check_pareto would show the numbers in their shortest form).
  if (!(o.lo > 0.0 && o.lo <= o.hi)) throw ConfigError("--pareto-range: need 0 < LO <= HI, got '" + r + "'");
  return o;
}

studies::SensitivityOptions read_sensitivity(const po::variables_map& vm) {
  studies::SensitivityOptions o;
  o.mode = studies::parse_sensitivity_mode(vm["sensitivities"].as<std::string>());
  o.step = vm["sensitivity-step"].as<double>();
  studies::check_sensitivity_options(o);
  return o;
}

/// LO:HI of --motor-tau-range, as given in the error.
std::pair<double, double> read_tau_range(const po::variables_map& vm) {
  const std::string r = trimmed(vm, "motor-tau-range");
  const std::size_t colon = r.find(':');
  if (colon == std::string::npos) throw ConfigError("--motor-tau-range: expected LO:HI, got '" + r + "'");
  const double lo = studies::parse_option_number(r.substr(0, colon), "--motor-tau-range");
  const double hi = studies::parse_option_number(r.substr(colon + 1), "--motor-tau-range");
  if (!(lo >= 0.0 && lo <= hi)) throw ConfigError("--motor-tau-range: need 0 <= LO <= HI (s), got '" + r + "'");
  return {lo, hi};
}

/// --robust K and its options; those options without --robust are refused (they would do nothing).
studies::RobustOptions read_robust(const po::variables_map& vm) {
  studies::RobustOptions o;
  if (!vm.count("robust")) {
    for (const char* name : {"robust-quantile", "mass-mismatch", "inertia-mismatch", "motor-tau-range"})
      if (!vm[name].defaulted()) throw ConfigError(std::string("--") + name + ": only with --robust K");
    return o;
  }
  const long long k = vm["robust"].as<long long>();
  if (k < 1) throw ConfigError("--robust: needs at least 1 mismatch, got " + std::to_string(k));
  o.mismatches = static_cast<std::size_t>(k);
  o.quantile = vm["robust-quantile"].as<double>();
  o.ranges.mass = vm["mass-mismatch"].as<double>();
  o.ranges.inertia = vm["inertia-mismatch"].as<double>();
  std::tie(o.ranges.tau_lo, o.ranges.tau_hi) = read_tau_range(vm);
  studies::check_robust_options(o);
  return o;
}

/// --scenarios: a list, 'all' or 'none'.
std::vector<std::string> read_scenarios(const po::variables_map& vm) {
  const std::string s = trimmed(vm, "scenarios");
  if (s == "all") return scenario_names();
  if (s == "none") return {};
  return text::split_list(s, ',');
}

/// The options that need no configuration, checked (check_optimize_options).
studies::OptimizeOptions read_optimize_options(const po::variables_map& vm, const CommonStudyOptions& common) {
  studies::OptimizeOptions o;
  o.seed = common.seed;
  o.search = read_search(vm);
  o.objective = read_objective(vm);
  o.pareto = read_pareto(vm);
  o.sensitivity = read_sensitivity(vm);
  o.robust = read_robust(vm);
  o.set.random = vm["random"].as<std::size_t>();
  o.set.validate = vm["validate"].as<std::size_t>();
  o.set.random_scenario = vm["random-scenario"].as<std::string>();
  studies::check_optimize_options(o);
  return o;
}

void warn_about_the_plant(const Config& base) {
  const auto& v = base.vehicle;
  if (base.controller.plant == "rotors" && v.motor_tau > 0.0 && v.rotor_spin == RotorSpin::paper)
    std::cerr << "varp optimize: warning: rotors plant with motor lag and vehicle.rotor_spin=paper: eq. (26)'s "
                 "spin signs make yaw unstable at hover for every law (README \"Plants and control laws\"); "
                 "--vehicle.rotor_spin=physical is the physical convention\n";
}

void report(const studies::OptimizeResult& r, const std::filesystem::path& written, bool quiet) {
  const studies::Evaluation& best = r.best_evaluation();
  if (!best.feasible())
    std::cerr << "varp optimize: warning: no feasible point found in " << text::count(r.search_evaluations, "evaluation")
              << "; best.ini holds the least violation (" << text_number(best.violation(), 4) << ")\n";
  // The held-out verdict is never silenced: with --quiet it goes to stderr as a warning.
  const std::string warning = studies::held_out_warning(r);
  if (quiet) {
    if (!warning.empty()) std::cerr << "varp optimize: warning: " << warning << "\n";
    return;
  }
  std::cout << "optimize: " << text::count(r.search_evaluations, "evaluation") << ", " << studies::result_line(r)
            << "; " << text_number(r.timing.evaluations_per_s(), 4) << " evaluations/s; wrote " << written.string() << "\n";
  if (!warning.empty()) std::cout << "optimize: " << warning << "\n";
  if (r.is_robust()) std::cout << "optimize: " << studies::robust_line(r) << "\n";
}

}  // namespace

int optimize_command(const Args& args) {
  return guarded("optimize", [&]() -> int {
    RunCommand cmd("optimize",
                   "--out DIR [--params P[=LO:HI],...] [--scenarios S,...] [--algorithm A] [--budget N] [options]",
                   kOptimizeAbout, ScenarioOption::not_offered);
    add_search_options(cmd.own_options());
    add_objective_options(cmd.own_options());
    add_robust_options(cmd.own_options());
    add_common_options(cmd.own_options());
    if (!cmd.parse(args)) return exit_ok;
    const po::variables_map& vm = cmd.vm();
    const CommonStudyOptions common = read_common_options(vm);
    const std::filesystem::path out = cmd.require_out();
    studies::OptimizeOptions o = read_optimize_options(vm, common);
    const Config& base = cmd.config();
    validate(base);
    o.linear = text::split_list(vm["linear"].as<std::string>(), ',');
    if (vm.count("params"))
      o.params = studies::parse_variable_requests(vm["params"].as<std::string>(), base, o.linear);
    o.set.scenarios = read_scenarios(vm);
    o.set.overrides = [&vm](Config& c) { apply_overrides(c, vm); };
    studies::check_optimize(o, base);
    OutputDir::check(out);  // refuse a bad --out before any flight
    if (cmd.check_only()) return cmd.report_check();
    if (!cmd.quiet()) warn_about_the_plant(base);

    engine::Context ctx(common.jobs, !cmd.quiet());
    const studies::OptimizeResult r = studies::run_optimize(o, base, ctx);
    if (ctx.is_root()) report(r, studies::write_optimize(r, cmd.run_record(), out), cmd.quiet());
    return exit_ok;
  });
}

}  // namespace varp::cli
