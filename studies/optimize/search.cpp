// The search strategy (search.hpp).
#include "varp/studies/optimize/search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "varp/sim/number_text.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/engine/stopwatch.hpp"

namespace varp::studies {

namespace {

constexpr const char* kDefaultPair = "GN_ISRES+LN_COBYLA";

/// The default pair: ISRES with 60 % of the budget (rounded up), then COBYLA from the best point
/// with what is left, unless the time limit is spent.
void global_then_local(SetEvaluator& ev, std::vector<HistoryRow>& history, Phase::Cache& cache,
                       const SearchOptions& o, std::size_t budget, const std::vector<double>& u0,
                       std::chrono::steady_clock::time_point t0, bool progress,
                       std::vector<PhaseResult>& results) {
  const std::size_t global_budget = std::max<std::size_t>(1, (budget * 6 + 9) / 10);
  Phase g(ev, history, cache, "global", global_budget, std::nullopt, false, progress);
  results.push_back({"global", g.run("GN_ISRES", u0, o.max_time, o.population)});
  const std::size_t local_budget = budget - g.evaluations();
  if (local_budget == 0) return;
  const std::vector<double> ub = to_unit(ev.vars(), history[best_row(history)].e.x);
  const double left = o.max_time > 0.0 ? o.max_time - seconds_since(t0) : 0.0;
  if (o.max_time > 0.0 && left <= 0.0) return;
  Phase l(ev, history, cache, "local", local_budget, std::nullopt, false, progress);
  results.push_back({"local", l.run("LN_COBYLA", ub, o.max_time > 0.0 ? left : 0.0, 0)});
}

}  // namespace

const std::vector<AlgorithmSpec>& algorithms() {
  static const std::vector<AlgorithmSpec> a{
      {kDefaultPair, "global ISRES with 60 % of the budget, then a COBYLA polish from the best point (default)"},
      {"GN_ISRES", "improved stochastic ranking evolution strategy (global, constraints by ranking)"},
      {"LN_COBYLA", "constrained optimisation by linear approximations (local, derivative-free)"},
      {"AUGLAG/LN_SBPLX", "augmented Lagrangian, Subplex subproblems (local)"},
      {"AUGLAG/LN_BOBYQA", "augmented Lagrangian, BOBYQA subproblems (local)"},
      {"AUGLAG/GN_DIRECT_L", "augmented Lagrangian, DIRECT-L subproblems (global)"},
      {"AUGLAG/GN_CRS2_LM", "augmented Lagrangian, controlled random search subproblems (global)"},
  };
  return a;
}

std::string algorithm_list() {
  std::vector<std::string> n;
  for (const auto& a : algorithms()) n.push_back(a.name);
  return text::join(n);
}

void check_algorithm(const std::string& name) {
  const auto& all = algorithms();
  if (std::none_of(all.begin(), all.end(), [&](const AlgorithmSpec& a) { return a.name == name; }))
    throw ConfigError("--algorithm: unknown algorithm '" + name + "' (valid: " + algorithm_list() + ")");
}

void check_search_options(const SearchOptions& o) {
  check_algorithm(o.algorithm);
  if (o.budget < 1) throw ConfigError("--budget: must be at least 1 evaluation, got " + std::to_string(o.budget));
  if (!(o.max_time >= 0.0) || !std::isfinite(o.max_time))
    throw ConfigError("--max-time: must be 0 (none) or a positive number of seconds");
}

std::size_t best_row(const std::vector<HistoryRow>& history, const std::vector<std::string>& phases,
                     bool time_only) {
  std::optional<std::size_t> best;
  const auto in = [&](const HistoryRow& h) {
    return phases.empty() || std::find(phases.begin(), phases.end(), h.phase) != phases.end();
  };
  const auto score = [&](const Evaluation& e) { return time_only ? e.time_agg : e.objective; };
  for (std::size_t i = 0; i < history.size(); ++i) {
    if (!in(history[i])) continue;
    const Evaluation& e = history[i].e;
    if (!best) {
      best = i;
      continue;
    }
    const Evaluation& b = history[*best].e;
    if (e.feasible() != b.feasible()) {
      if (e.feasible()) best = i;
    } else if (e.feasible() ? score(e) < score(b) : e.violation() < b.violation()) {
      best = i;
    }
  }
  if (!best) throw std::invalid_argument("best_row: no row of the history is in the given phases");
  return *best;
}

std::vector<PhaseResult> search(SetEvaluator& ev, std::vector<HistoryRow>& history, const SearchOptions& o,
                                bool progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<double> x0 = start_point(ev.vars());
  const std::vector<double> u0 = to_unit(ev.vars(), x0);
  Phase::Cache cache;
  history.push_back({history.size() + 1, "start", ev.evaluate(x0, std::nullopt)});
  cache[u0] = history.size() - 1;
  std::vector<PhaseResult> results;
  const std::size_t budget = o.budget > 1 ? o.budget - 1 : 0;
  if (budget == 0) return results;
  if (o.algorithm == kDefaultPair) {
    global_then_local(ev, history, cache, o, budget, u0, t0, progress, results);
  } else {
    Phase p(ev, history, cache, "search", budget, std::nullopt, false, progress);
    results.push_back({"search", p.run(o.algorithm, u0, o.max_time, o.population)});
  }
  return results;
}

double pareto_factor(const ParetoOptions& o, std::size_t k) {
  if (o.levels == 1) return o.lo;
  return o.lo + (o.hi - o.lo) * static_cast<double>(k) / static_cast<double>(o.levels - 1);
}

void check_pareto(const ParetoOptions& o) {
  if (o.levels > 100) throw ConfigError("--pareto: at most 100 levels");
  if (o.levels > 0 && o.budget < 1) throw ConfigError("--pareto-budget: must be at least 1 evaluation");
  if (!(o.lo > 0.0 && o.lo <= o.hi))
    throw ConfigError("--pareto-range: need 0 < LO <= HI, got '" + format_number(o.lo) + ":" +
                      format_number(o.hi) + "'");
}

ParetoFront pareto_front(SetEvaluator& ev, std::vector<HistoryRow>& history, const ParetoOptions& o,
                         const Evaluation& best, std::vector<PhaseResult>& results, bool progress) {
  ParetoFront front;
  const std::vector<double> ub = to_unit(ev.vars(), best.x);
  for (std::size_t k = 0; k < o.levels; ++k) {
    const double bound = pareto_factor(o, k) * best.effort_agg;
    const std::string name = "pareto" + std::to_string(k + 1);
    Phase::Cache level_cache;
    Phase p(ev, history, level_cache, name, o.budget, bound, true, progress);
    results.push_back({name, p.run("LN_COBYLA", ub, 0.0, 0)});
    const std::size_t r = best_row(history, {name}, true);
    if (history[r].e.feasible())
      front.points.push_back({k + 1, bound, r});
    else
      ++front.missing;
  }
  return front;
}

}  // namespace varp::studies
