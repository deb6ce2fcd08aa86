// The search strategy of `varp optimize`: the start point first (evaluation 1 is always the base
// configuration), then either the default GN_ISRES+LN_COBYLA (a global ISRES search with 60 % of
// the budget, then a COBYLA polish from the best point found) or one algorithm with the whole
// budget; optionally the Pareto levels afterwards (epsilon constraints on the effort: minimise the
// aggregated time subject to the constraints and E_agg <= eps_k, LN_COBYLA from the best point).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "varp/studies/optimize/phase.hpp"

namespace varp::studies {

struct AlgorithmSpec {
  std::string name;
  std::string about;
};

/// The algorithms of --algorithm, the default first.
const std::vector<AlgorithmSpec>& algorithms();
/// Their names, ", "-separated.
std::string algorithm_list();
/// ConfigError("--algorithm: unknown algorithm 'x' (valid: ...)") unless name is one of them.
void check_algorithm(const std::string& name);

/// Index into history of the best row of the given phases (all if empty): the lowest objective
/// (or, with time_only, aggregated time) among feasible rows, the earliest on ties; if none is
/// feasible, the least violation (the earliest on ties). Throws std::invalid_argument if no row
/// matches.
std::size_t best_row(const std::vector<HistoryRow>& history, const std::vector<std::string>& phases = {},
                     bool time_only = false);

struct SearchOptions {
  std::string algorithm = "GN_ISRES+LN_COBYLA";
  std::size_t budget = 300;   // evaluations, the start included
  double max_time = 0.0;      // wall-clock limit of the search (s; 0 = none)
  std::size_t population = 0;  // GN_ISRES (0 = NLopt's default)
};

/// Refuse an unknown algorithm (--algorithm), a budget below 1 (--budget) or a negative or
/// non-finite time limit (--max-time), in that order.
void check_search_options(const SearchOptions& o);

/// What NLopt returned in one phase.
struct PhaseResult {
  std::string phase, result;
};

/// Evaluate the start point of the variables into history (phase "start"), then search with the
/// rest of the budget: phases "global" and "local" (the default pair) or "search".
std::vector<PhaseResult> search(SetEvaluator& ev, std::vector<HistoryRow>& history, const SearchOptions& o,
                                bool progress);

struct ParetoOptions {
  std::size_t levels = 0;      // --pareto K
  double lo = 0.5, hi = 1.5;   // --pareto-range: effort bounds as multiples of the best effort
  std::size_t budget = 60;     // --pareto-budget: evaluations per level
};

/// Refuse more than 100 levels (--pareto), a level budget below 1 with levels (--pareto-budget)
/// and a range without 0 < lo <= hi (--pareto-range), in that order.
void check_pareto(const ParetoOptions& o);

/// The effort bound of level k (0-based) as a multiple of the best point's effort: lo for one
/// level, else lo + (hi - lo) k / (K - 1).
double pareto_factor(const ParetoOptions& o, std::size_t k);

struct ParetoPoint {
  std::size_t level = 0;  // 1-based
  double bound = 0.0;     // the effort bound eps_k
  std::size_t row = 0;    // into history
};

struct ParetoFront {
  std::vector<ParetoPoint> points;  // the levels with a feasible point
  std::size_t missing = 0;          // levels without one
};

/// The Pareto levels from `best` (phases "pareto1", ...), appending their evaluations to history
/// and NLopt's results to `results`.
ParetoFront pareto_front(SetEvaluator& ev, std::vector<HistoryRow>& history, const ParetoOptions& o,
                         const Evaluation& best, std::vector<PhaseResult>& results, bool progress);

}  // namespace varp::studies
