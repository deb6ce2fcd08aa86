// run_optimize (optimize.hpp): the options, the variables, the set, the search, the Pareto levels
// and the validation.
#include <nlopt.hpp>

#include <chrono>
#include <cmath>
#include <unistd.h>

#include "varp/sim/parameters.hpp"
#include "varp/studies/optimize/optimize.hpp"
#include "varp/studies/engine/stopwatch.hpp"

namespace varp::studies {

void check_optimize_options(const OptimizeOptions& o) {
  check_search_options(o.search);
  check_objective(o.objective);
  check_pareto(o.pareto);
  check_sensitivity_options(o.sensitivity);
  check_scenario_options(o.set);
  check_robust_options(o.robust);
  if (!o.robust.enabled()) return;
  // The sensitivities and the Pareto levels are those of the nominal objective: not offered for
  // the robust one rather than reported for the wrong objective.
  if (o.pareto.levels > 0) throw ConfigError("--pareto: not available with --robust");
  if (o.sensitivity.mode == SensitivityMode::on) throw ConfigError("--sensitivities: not available with --robust");
  if (o.set.validate == 0)
    throw ConfigError("--validate: --robust compares the gains on held-out flights, at least 1 is needed");
}

namespace {

/// With --robust: the nominal search first, with the same options and budget (its cost is 1/K of
/// the robust search's), from the same nlopt::srand seed.
void nominal_search(OptimizeResult& r, engine::Context& ctx, bool progress) {
  nlopt::srand(static_cast<unsigned long>(r.options.seed));
  SetEvaluator ev(ctx, r.set.flights, r.variables, r.options.objective, r.base.vehicle.w_min);
  search(ev, r.nominal_history, r.options.search, progress);
  r.nominal_best = best_row(r.nominal_history);
  r.timing.nominal_evaluation_s = ev.seconds();
  r.timing.nominal_evaluations = ev.count();
}

}  // namespace

void check_optimize(const OptimizeOptions& o, const Config& base) {
  check_optimize_options(o);
  validate(base);
  ScenarioSet set = make_scenario_set(o.set, o.seed, make_variables(o.params, base, o.linear));
  add_mismatches(set, o.robust, o.seed);
}

OptimizeResult run_optimize(const OptimizeOptions& o, const Config& base, engine::Context& ctx) {
  check_optimize_options(o);
  validate(base);
  OptimizeResult r;
  r.options = o;
  r.base = base;
  r.variables = make_variables(o.params, base, o.linear);
  r.set = make_scenario_set(o.set, o.seed, r.variables);
  add_mismatches(r.set, o.robust, o.seed);
  r.constraint_names = constraint_names(o.objective, o.pareto.levels > 0);

  const bool progress = ctx.progress() && ctx.is_root() && ::isatty(2);
  const auto t0 = std::chrono::steady_clock::now();
  if (o.robust.enabled()) nominal_search(r, ctx, progress);
  nlopt::srand(static_cast<unsigned long>(o.seed));
  SetEvaluator ev(ctx, r.set.searched(), r.variables, o.objective, base.vehicle.w_min);
  if (o.robust.enabled()) ev.set_robust(o.robust.mismatches, o.robust.quantile);
  r.nlopt_results = search(ev, r.history, o.search, progress);
  r.search_evaluations = r.history.size();
  r.best = best_row(r.history);
  // A copy: the Pareto levels append to the history.
  const Evaluation best = r.best_evaluation();
  if (o.pareto.levels > 0) r.pareto = pareto_front(ev, r.history, o.pareto, best, r.nlopt_results, progress);
  r.timing.wall_s = seconds_since(t0);
  r.validation = validate_points(ev, r.set.held_out, r.start(), best, base.vehicle.w_min);
  if (r.is_robust())
    r.robust = validate_robust(ev, r.set, o.robust.quantile, base.vehicle.w_min, r.start().x,
                               r.nominal_history[r.nominal_best].e.x, best.x);
  // After the search and outside history.csv: the probes are not points of the search.
  r.sensitivities.reason = o.robust.enabled()
                               ? "not computed with --robust (they would be those of the nominal objective)"
                               : sensitivities_skipped(o.sensitivity, r.variables.size(), o.search.budget);
  r.sensitivities.step = o.sensitivity.step;
  if (r.sensitivities.reason.empty())
    r.sensitivities = objective_sensitivities(ctx, r.set.flights, r.variables, o.objective, base.vehicle.w_min,
                                              best.x, o.sensitivity.step);
  r.timing.evaluation_s = ev.seconds();
  r.timing.evaluations = ev.count();
  r.timing.jobs = ctx.threads();
  r.timing.ranks = ctx.ranks();
  return r;
}

}  // namespace varp::studies
