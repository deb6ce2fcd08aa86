// The validation of `varp optimize`: the start and the best point flown on held-out random flights
// (seeds derive_seed(seed, kValidationOffset + i), not used in the search), validation.csv and
// validation.md.
#pragma once

#include <cstddef>
#include <vector>

#include "varp/studies/optimize/objective.hpp"
#include "varp/studies/optimize/phase.hpp"
#include "varp/studies/optimize/scenario_set.hpp"

namespace varp::studies {

struct Validation {
  std::vector<FlightResult> start, best;  // the held-out flights at the start and the best point
  SetSummary start_summary, best_summary;
};

/// One point on the held-out flights with and without the held-out mismatches (--robust).
struct RobustPoint {
  std::vector<double> x;
  double nominal = 0.0;                 // the objective without a mismatch
  double quantile = 0.0, worst = 0.0;   // the q-quantile and the largest of the per-mismatch objectives
  std::vector<double> per_mismatch;     // in the order of the held-out mismatches
  std::size_t within_limits = 0, n = 0;  // flights within every limit, of all the mismatched flights
};

/// The start, the nominal search's best and the robust search's best on the held-out flights under
/// the held-out mismatches (a seed offset the search does not use).
struct RobustValidation {
  RobustPoint start, nominal, robust;
  bool computed() const { return robust.n > 0; }
};

/// Fly the held-out flights without and under each held-out mismatch at the three points, in one
/// batch (the same numbers for any number of threads and ranks).
RobustValidation validate_robust(const SetEvaluator& ev, const ScenarioSet& set, double q, double w_min,
                                 const std::vector<double>& start, const std::vector<double>& nominal,
                                 const std::vector<double>& robust);

/// Fly the held-out flights at the two points (none if there are no held-out flights).
Validation validate_points(const SetEvaluator& ev, const std::vector<Flight>& held_out, const Evaluation& start,
                           const Evaluation& best, double w_min);

}  // namespace varp::studies
