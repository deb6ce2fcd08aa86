// The validation of `varp optimize`: the start and the best point flown on held-out random flights
// (seeds derive_seed(seed, kValidationOffset + i), not used in the search), validation.csv and
// validation.md.
#pragma once

#include <vector>

#include "varp/studies/optimize/objective.hpp"
#include "varp/studies/optimize/phase.hpp"
#include "varp/studies/optimize/scenario_set.hpp"

namespace varp::studies {

struct Validation {
  std::vector<FlightResult> start, best;  // the held-out flights at the start and the best point
  SetSummary start_summary, best_summary;
};

/// Fly the held-out flights at the two points (none if there are no held-out flights).
Validation validate_points(const SetEvaluator& ev, const std::vector<Flight>& held_out, const Evaluation& start,
                           const Evaluation& best, double w_min);

}  // namespace varp::studies
