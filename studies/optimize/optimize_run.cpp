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
}

void check_optimize(const OptimizeOptions& o, const Config& base) {
  check_optimize_options(o);
  validate(base);
  make_scenario_set(o.set, o.seed, make_variables(o.params, base, o.linear));
}

OptimizeResult run_optimize(const OptimizeOptions& o, const Config& base, engine::Context& ctx) {
  check_optimize_options(o);
  validate(base);
  OptimizeResult r;
  r.options = o;
  r.base = base;
  r.variables = make_variables(o.params, base, o.linear);
  r.set = make_scenario_set(o.set, o.seed, r.variables);
  r.constraint_names = constraint_names(o.objective, o.pareto.levels > 0);

  const bool progress = ctx.progress() && ctx.is_root() && ::isatty(2);
  nlopt::srand(static_cast<unsigned long>(o.seed));
  SetEvaluator ev(ctx, r.set.flights, r.variables, o.objective, base.vehicle.w_min);
  const auto t0 = std::chrono::steady_clock::now();
  r.nlopt_results = search(ev, r.history, o.search, progress);
  r.search_evaluations = r.history.size();
  r.best = best_row(r.history);
  // A copy: the Pareto levels append to the history.
  const Evaluation best = r.best_evaluation();
  if (o.pareto.levels > 0) r.pareto = pareto_front(ev, r.history, o.pareto, best, r.nlopt_results, progress);
  r.timing.wall_s = seconds_since(t0);
  r.validation = validate_points(ev, r.set.held_out, r.start(), best, base.vehicle.w_min);
  // After the search and outside history.csv: the probes are not points of the search.
  r.sensitivities.reason = sensitivities_skipped(o.sensitivity, r.variables.size(), o.search.budget);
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
