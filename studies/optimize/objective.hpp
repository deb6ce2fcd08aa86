// The objective and the constraints of `varp optimize` (docs/studies/optimize.md).
//
// Per flight i:
//   T_i = time_to_target                          settled on the final target (met_target)
//       = sim.tf + k_miss final_distance          status ok but not settled by sim.tf
//       = 2 sim.tf + k_miss final_distance        stopped early (diverged, upside down, failure)
//     (k_miss = 10 s/m: a finite penalty, ordered by how close the flight got), or with the itae
//     time measure T_i = int t |q_t - q| dt, a stopped flight's last distance held to sim.tf;
//   E_i = integrated_effort (eq. 50 integrated, rad/s);  J_i = w_t T_i + w_e E_i.
// Objective J = mean_i J_i (Aggregate::mean) or the J_i of the flight with the largest J_i (worst;
// T and E are that flight's). Constraints (c <= 0 feasible; flight_limits.hpp), in this order:
//   c_band    = max_i band_violation_i        (rad/s) every allocated rotor speed in [w_min, w_max]
//   c_w2      = -min_i min_w2_i / w_min^2     (1)     realizable allocation w^2 >= 0
//   c_r33     = -min_i min_r33_i              (1)     R33 > 0
//   c_stopped = number of flights not ok      (1)     no flight diverged or failed
//   c_tilt    = max_i max_tilt_deg_i - max_tilt (deg), if a tilt bound is given
//   c_clearance = M - min_i min_clearance_i  (m)   if --min-clearance M is given: the signed worst
//               clearance to the obstacles over the flights (docs/obstacles.md); a collision counts
//               with its negative penetration (the chord's minimum at the stop), so the constraint
//               is continuous in the gains across the collision boundary
//   c_effort  = E_agg - epsilon                        (Pareto levels only)
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/sim/summary.hpp"

namespace varp::studies {

constexpr double kMissPenalty = 10.0;   // k_miss (s/m): an unsettled flight's distance penalty
constexpr double kBadConstraint = 1e6;  // a non-finite constraint value, as NLopt sees it

enum class Aggregate { mean, worst };
enum class TimeMeasure { settling, itae };
const char* to_string(Aggregate a);    // "mean", "worst"
const char* to_string(TimeMeasure m);  // "settling", "itae"

struct ObjectiveSpec {
  double w_t = 1.0;   // (1/s) per second of time measure (settling) or per m s^2 (itae)
  double w_e = 10.0;  // (s/rad) per rad/s of integrated effort
  Aggregate aggregate = Aggregate::mean;
  TimeMeasure measure = TimeMeasure::settling;
  std::optional<double> max_tilt;  // (deg)
  std::optional<double> min_clearance;  // (m): c_clearance
};

/// Refuse weights and a tilt bound out of range: ConfigError naming --w-time, --w-effort (finite,
/// >= 0, not both 0), --max-tilt (in (0, 180) degrees) or --min-clearance (finite), in that order.
void check_objective(const ObjectiveSpec& o);

/// One flight's contribution: the typed row of a flight of the set (Context::map).
struct FlightResult {
  FlightStatus status = FlightStatus::ok;
  bool met = false;      // met_target
  double time = 0.0;     // T_i
  double effort = 0.0;   // E_i (rad/s)
  double band = 0.0, min_w2 = 0.0, min_r33 = 0.0, max_tilt = 0.0;  // Summary::limits, max_tilt_deg
  std::optional<double> time_to_target;
  std::optional<double> clearance;  // Summary::min_clearance (m); none without obstacles

  /// The contribution of a flight of configuration c with summary s.
  static FlightResult of(const Summary& s, const Config& c, const ObjectiveSpec& o);
  /// J_i = w_t T_i + w_e E_i.
  double objective(const ObjectiveSpec& o) const { return o.w_t * time + o.w_e * effort; }
  /// Within every limit: band, w^2 >= 0, R33 > 0, status ok, the tilt bound and the clearance
  /// bound if any.
  bool within_limits(const ObjectiveSpec& o) const;

  /// Space-separated exact numbers (no tab, no newline); from_text(to_text()) gives back the row.
  std::string to_text() const;
  static FlightResult from_text(std::string_view text);
  bool operator==(const FlightResult&) const = default;
};

/// A constraint value as NLopt sees it: finite values unchanged, NaN (an undefined margin) and
/// +inf as the violation kBadConstraint, -inf (no instant to measure, e.g. a flight that stopped
/// at t = 0; that flight is counted by c_stopped) as the satisfied -kBadConstraint.
double nlopt_value(double v);

/// One evaluation of the set at one point.
struct Evaluation {
  std::vector<double> x;  // physical values of the variables
  std::vector<FlightResult> flights;
  double objective = 0.0, time_term = 0.0, effort_term = 0.0;  // J and its two terms
  double time_agg = 0.0, effort_agg = 0.0;                     // aggregated T and E (raw)
  std::size_t settled = 0;
  std::vector<double> c;  // constraints (c <= 0 feasible), in constraint_names() order
  bool feasible() const;
  /// The largest constraint value as NLopt sees it (nlopt_value), 0 if none is positive.
  double violation() const;
};

/// The names of the constraints, in Evaluation::c order: c_band, c_w2, c_r33, c_stopped, then
/// c_tilt with a tilt bound, c_clearance with a clearance bound and c_effort with Pareto levels.
std::vector<std::string> constraint_names(const ObjectiveSpec& o, bool pareto);

/// The evaluation of the flights at x: the objective, its terms and the constraints (w_min: the
/// vehicle's, for c_w2; effort_bound: the Pareto level's epsilon, adds c_effort).
Evaluation aggregate(std::vector<double> x, std::vector<FlightResult> flights, const ObjectiveSpec& o,
                     double w_min, std::optional<double> effort_bound = std::nullopt);

/// What validation.md reports of a set of flights at one point.
struct SetSummary {
  double objective = 0.0, time = 0.0, effort = 0.0, worst_band = 0.0;
  std::size_t settled = 0, within_limits = 0, n = 0;
  std::optional<double> min_clearance;  // the smallest over the flights with obstacles (m)
  std::size_t collisions = 0;
};
SetSummary summarise(const std::vector<FlightResult>& flights, const ObjectiveSpec& o, double w_min);

}  // namespace varp::studies
