// The validation on held-out flights (validation.hpp).
#include "varp/studies/optimize/validation.hpp"

#include "varp/studies/optimize/mismatch.hpp"

namespace varp::studies {

namespace {

/// A point's rows: the held-out flights (nominal) first, then the K blocks of the held-out set
/// under the held-out mismatches.
RobustPoint robust_point(std::vector<double> x, const std::vector<FlightResult>& rows, std::size_t m,
                         std::size_t blocks, const ObjectiveSpec& o, double q, double w_min) {
  RobustPoint p;
  p.x = std::move(x);
  const auto split = rows.begin() + static_cast<std::ptrdiff_t>(m);
  p.nominal = aggregate({}, {rows.begin(), split}, o, w_min).objective;
  const std::vector<FlightResult> mismatched(split, rows.end());
  p.per_mismatch = block_objectives(mismatched, blocks, o, w_min);
  p.quantile = p.per_mismatch[quantile_index(p.per_mismatch, q)];
  p.worst = p.per_mismatch[quantile_index(p.per_mismatch, 1.0)];
  p.n = mismatched.size();
  for (const auto& f : mismatched) p.within_limits += f.within_limits(o);
  return p;
}

}  // namespace

RobustValidation validate_robust(const SetEvaluator& ev, const ScenarioSet& set, double q, double w_min,
                                 const std::vector<double>& start, const std::vector<double>& nominal,
                                 const std::vector<double>& robust) {
  RobustValidation v;
  const std::size_t k = set.held_out_mismatches.size();
  if (k == 0 || set.held_out.empty()) return v;
  std::vector<Flight> flights = set.held_out;
  for (auto& f : under_mismatches(set.held_out, set.held_out_mismatches, "h")) flights.push_back(std::move(f));
  const auto rows = ev.fly(flights, {start, nominal, robust});
  const std::size_t m = set.held_out.size();
  v.start = robust_point(start, rows[0], m, k, ev.spec(), q, w_min);
  v.nominal = robust_point(nominal, rows[1], m, k, ev.spec(), q, w_min);
  v.robust = robust_point(robust, rows[2], m, k, ev.spec(), q, w_min);
  return v;
}

Validation validate_points(const SetEvaluator& ev, const std::vector<Flight>& held_out, const Evaluation& start,
                           const Evaluation& best, double w_min) {
  Validation v;
  if (!held_out.empty()) {
    v.start = ev.fly(held_out, start.x);
    v.best = ev.fly(held_out, best.x);
  }
  v.start_summary = summarise(v.start, ev.spec(), w_min);
  v.best_summary = summarise(v.best, ev.spec(), w_min);
  return v;
}

}  // namespace varp::studies
