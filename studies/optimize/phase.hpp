// One NLopt run of `varp optimize` on the unit cube: the objective and constraint callbacks, the
// evaluation budget (distinct evaluations of the scenario set: NLopt asks for the objective and
// the constraints at one point, which is evaluated once) and the cache of evaluated points.
#pragma once

#include <cstddef>
#include <exception>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "varp/studies/engine/context.hpp"
#include "varp/studies/optimize/objective.hpp"
#include "varp/studies/optimize/scenario_set.hpp"
#include "varp/studies/optimize/variables.hpp"

namespace varp::studies {

/// One evaluation of the history: its 1-based index (history.csv's eval), its phase ("start",
/// "global", "local", "search", "pareto<k>") and the evaluation.
struct HistoryRow {
  std::size_t index = 0;
  std::string phase;
  Evaluation e;
};

/// Evaluates the scenario set at points on ctx's threads and ranks, counting the evaluations and
/// the time they take.
class SetEvaluator {
 public:
  SetEvaluator(engine::Context& ctx, std::vector<Flight> flights, std::vector<Variable> vars, ObjectiveSpec o,
               double w_min)
      : ctx_(ctx), flights_(std::move(flights)), vars_(std::move(vars)), o_(std::move(o)), w_min_(w_min) {}

  /// The flights of `flights` (the set or others: the held-out ones) at physical point x.
  std::vector<FlightResult> fly(const std::vector<Flight>& flights, const std::vector<double>& x) const {
    return studies::fly(ctx_, flights, vars_, x, o_);
  }
  /// `flights` at each of `points`, in one batch (fly_points).
  std::vector<std::vector<FlightResult>> fly(const std::vector<Flight>& flights,
                                             const std::vector<std::vector<double>>& points) const {
    return studies::fly_points(ctx_, flights, vars_, points, o_);
  }
  /// The set at x (effort_bound: a Pareto level's c_effort).
  Evaluation evaluate(const std::vector<double>& x, std::optional<double> effort_bound);
  /// Evaluate robustly from now on: the set is `blocks` equal blocks, one per mismatch, and the
  /// objective is their q-quantile (aggregate_robust).
  void set_robust(std::size_t blocks, double q) {
    blocks_ = blocks;
    quantile_ = q;
  }

  const std::vector<Variable>& vars() const { return vars_; }
  const ObjectiveSpec& spec() const { return o_; }
  std::size_t count() const { return count_; }
  double seconds() const { return seconds_; }

 private:
  engine::Context& ctx_;
  std::vector<Flight> flights_;
  std::vector<Variable> vars_;
  ObjectiveSpec o_;
  double w_min_;
  std::size_t blocks_ = 0;  // 0: the plain aggregate
  double quantile_ = 1.0;
  std::size_t count_ = 0;
  double seconds_ = 0.0;
};

/// One NLopt run on the unit cube, recording every distinct evaluation in `history`.
class Phase {
 public:
  /// unit point -> history index, shared by the phases of one problem (the search and its polish;
  /// each Pareto level has its own, its constraints differ).
  using Cache = std::map<std::vector<double>, std::size_t>;
  /// time_only: minimise the aggregated time (the Pareto levels) instead of the objective.
  Phase(SetEvaluator& ev, std::vector<HistoryRow>& history, Cache& cache, std::string name, std::size_t budget,
        std::optional<double> effort_bound, bool time_only, bool progress)
      : ev_(ev), history_(history), cache_(cache), name_(std::move(name)), budget_(budget),
        effort_bound_(effort_bound), time_only_(time_only), progress_(progress) {}

  /// Run `algorithm` (an entry of algorithms() other than the default pair) from unit point u0
  /// (clamped to the cube). Returns NLopt's result as text; a stop by the budget is
  /// MAXEVAL_REACHED. An exception of an evaluation is rethrown.
  std::string run(const std::string& algorithm, std::vector<double> u0, double max_time, std::size_t population);

  /// Distinct evaluations made by this phase.
  std::size_t evaluations() const { return evals_; }

 private:
  std::size_t constraint_count() const;
  const Evaluation* at(const double* u, std::size_t n);
  void show_progress() const;
  static double objective_cb(unsigned n, const double* u, double* grad, void* data);
  static void constraint_cb(unsigned m, double* c, unsigned n, const double* u, double* grad, void* data);

  SetEvaluator& ev_;
  std::vector<HistoryRow>& history_;
  Cache& cache_;
  std::string name_;
  std::size_t budget_;
  std::optional<double> effort_bound_;
  bool time_only_, progress_;
  std::size_t evals_ = 0;
  bool stopped_for_budget_ = false;
  std::exception_ptr error_;
};

}  // namespace varp::studies
