// The validation on held-out flights (validation.hpp).
#include "varp/studies/optimize/validation.hpp"

namespace varp::studies {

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
