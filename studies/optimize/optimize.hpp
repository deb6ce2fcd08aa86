// `varp optimize`: NLopt searches controller parameters (by default the gains of controller.law)
// for the least w_t T + w_e E over a scenario set, under the rotor-speed limits, as a reproducible
// computation (docs/studies/optimize.md).
//
// The pieces, one file each: variables.hpp (the decision variables and their unit-cube mapping),
// objective.hpp (per-flight objective, aggregate() to an Evaluation with its constraints),
// scenario_set.hpp (catalog, random and held-out flights), phase.hpp (one NLopt run: callbacks,
// budget, cache), search.hpp (the default GN_ISRES+LN_COBYLA, single algorithms, best_row, the
// Pareto levels), validation.hpp (held-out flights) and optimize_write.cpp (the files).
//
// --budget counts distinct evaluations of the scenario set, the start point (evaluation 1: the
// base configuration) included. nlopt::srand(seed) makes the stochastic algorithms repeat; a time
// limit makes a run time-dependent. The evaluations of a set run on the Context's threads and MPI
// ranks; the results do not depend on either. The study is not resumable: it never calls
// Context::begin, so the flights of an evaluation are never logged (a resume_in is ignored).
//
// Outputs (write_optimize): history.csv (every evaluation), best.ini (the best feasible values, a
// config for varp simulate/reproduce --config), best_config.ini (the complete configuration of the
// search at that point: `varp simulate --config best_config.ini --scenario X` replays the search's
// flight X), best_flights.csv (the set at the best point),
// validation.csv / validation.md (start and best on the held-out flights), pareto.csv (Pareto
// levels), mismatches.csv and robust.csv (--robust), optimize.md, summary.json (both with the
// objective's sensitivities at the best point, sensitivity.hpp), config.ini, manifest.json.
//
// --robust K (mismatch.hpp): the search minimises the worst case (or a quantile) over K seeded
// model mismatches, after a nominal search with the same budget; validation.hpp compares the two
// optima on held-out flights under held-out mismatches.
//
//   OptimizeOptions o;  o.set.scenarios = {"horizontal"};  o.search.budget = 20;
//   engine::Context ctx(2);
//   const OptimizeResult r = run_optimize(o, base, ctx);   // r.history, r.best_evaluation()
//   write_optimize(r, record, "opt");                       // history.csv, best.ini, ...
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/studies/engine/context.hpp"
#include "varp/studies/engine/run_record.hpp"
#include "varp/studies/optimize/mismatch.hpp"
#include "varp/studies/optimize/objective.hpp"
#include "varp/studies/optimize/phase.hpp"
#include "varp/studies/optimize/scenario_set.hpp"
#include "varp/studies/optimize/search.hpp"
#include "varp/studies/optimize/sensitivity.hpp"
#include "varp/studies/optimize/validation.hpp"
#include "varp/studies/optimize/variables.hpp"

namespace varp::studies {

struct OptimizeOptions {
  std::vector<VariableRequest> params;  // --params (empty: default_params(controller.law))
  std::vector<std::string> linear;      // --linear
  ScenarioSetOptions set;               // --scenarios, --random, --random-scenario, --validate
  SearchOptions search;                 // --algorithm, --budget, --max-time, --population
  ObjectiveSpec objective;              // --w-time, --w-effort, --aggregate, --time-measure, --max-tilt
  ParetoOptions pareto;                 // --pareto, --pareto-range, --pareto-budget
  SensitivityOptions sensitivity;       // --sensitivities, --sensitivity-step
  RobustOptions robust;                 // --robust, --robust-quantile, --mass-mismatch, ...
  std::uint64_t seed = 1;               // --seed: the random flights' seeds and nlopt::srand
};

/// Refuse options out of range: ConfigError naming the option (--algorithm, --budget, --max-time,
/// --w-time, --w-effort, --max-tilt, --pareto, --pareto-budget, --pareto-range, --random,
/// --validate, --sensitivity-step, --robust and its ranges; with --robust also --pareto and
/// --sensitivities on, which it does not offer, and --validate 0: it needs held-out flights).
void check_optimize_options(const OptimizeOptions& o);

/// Every check run_optimize makes before the first flight: the options, base (validate), the
/// variables and the flights. For callers that refuse bad input before preparing their outputs.
void check_optimize(const OptimizeOptions& o, const Config& base);

/// Measurements (machine-dependent; not part of the reproducible results).
struct OptimizeTiming {
  double wall_s = 0.0;        // the search and the Pareto levels (with --robust, both searches)
  double evaluation_s = 0.0;  // of which evaluating the set (with --robust, the robust search's)
  std::size_t evaluations = 0;
  double nominal_evaluation_s = 0.0;  // with --robust: the nominal search's evaluations
  std::size_t nominal_evaluations = 0;
  int jobs = 1, ranks = 1;
  double evaluations_per_s() const {
    return evaluation_s > 0.0 ? static_cast<double>(evaluations) / evaluation_s : 0.0;
  }
};

struct OptimizeResult {
  OptimizeOptions options;
  Config base;
  std::vector<Variable> variables;
  ScenarioSet set;
  std::vector<std::string> constraint_names;  // history.csv's constraint columns
  std::vector<HistoryRow> history;            // every evaluation, in order
  std::size_t search_evaluations = 0;         // rows of the start and the search (before the Pareto levels)
  std::size_t best = 0;                       // into history: best_row of the start and the search
  std::vector<PhaseResult> nlopt_results;     // per phase
  ParetoFront pareto;
  Validation validation;
  ObjectiveSensitivities sensitivities;       // at the best point of the search (or why not)
  // With --robust: history is the robust search; the nominal search (the same options without
  // --robust, run first) is kept for the comparison on the held-out mismatches.
  std::vector<HistoryRow> nominal_history;
  std::size_t nominal_best = 0;  // into nominal_history
  RobustValidation robust;
  OptimizeTiming timing;

  const Evaluation& start() const { return history.front().e; }
  const Evaluation& best_evaluation() const { return history[best].e; }
  bool is_robust() const { return !nominal_history.empty(); }
};

/// Search from base: the start values of the variables, the vehicle's w_min (c_w2) and the law and
/// plant named in the outputs; each flight is its catalog scenario with o.set.overrides applied
/// (the command line: base = defaults + --config + flags, the same overrides), then the start
/// values. base is validated here. Throws ConfigError for bad options (check_optimize_options),
/// variables (make_variables) or flights (make_scenario_set) before any flight is flown, and
/// rethrows an exception of a flight.
OptimizeResult run_optimize(const OptimizeOptions& o, const Config& base, engine::Context& ctx);

/// The in-sample and the held-out result in one line, for stdout and the top of optimize.md (lower
/// is better for both): "objective 52.6 -> 51.02 in-sample (2 flights, feasible); held-out 84.27 ->
/// 136.5 (20 random flights of horizontal, 20 -> 20 within the limits)", or "...; no held-out
/// flights (--validate 0)".
std::string result_line(const OptimizeResult& r);

/// With --robust, what robustness costs and buys on the held-out mismatches, nominal optimum ->
/// robust optimum: "robustness costs +4.1 % of the nominal objective (50 -> 52.05) and buys +16 % of
/// the worst (95.3 -> 80.05), nominal optimum -> robust optimum on 8 held-out mismatches" (the
/// worst, or the --robust-quantile); empty without --robust.
std::string robust_line(const OptimizeResult& r);

/// When the best point is worse than the start on the held-out flights (a higher objective, or
/// fewer flights within the limits): the sentence saying so, by how much, and what to do about it
/// (more scenarios, random flights); empty otherwise and without held-out flights. With --robust:
/// the same for the quantile over the held-out mismatches (what the robust search minimised).
std::string held_out_warning(const OptimizeResult& r);

/// The files write_optimize writes, in order (validation.* with held-out flights, pareto.csv with
/// Pareto levels).
std::vector<std::string> optimize_files(const OptimizeResult& r);

/// Write them into out (a results directory, replaced as a whole; rank 0 only). Returns the
/// directory written (out without a trailing separator).
std::filesystem::path write_optimize(const OptimizeResult& r, const engine::RunRecord& run,
                                     const std::filesystem::path& out);

}  // namespace varp::studies
