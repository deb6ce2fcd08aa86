// What a flight reports (Summary): its status, the metrics of summary.json, the margins of the
// rotor limits, and the registry of metrics by name (the responses of sweeps and optimisations),
// with the one definition of success and its named variants.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "varp/integrators/options.hpp"
#include "varp/lie/types.hpp"
#include "varp/model/vehicle.hpp"
#include "varp/sim/flight_limits.hpp"

namespace varp {

/// The root-mean-square deviation of the four rotor speeds w (rad/s) from the hover speed w_hover,
/// sqrt(mean_i (w_i - w_hover)^2) (rad/s): 0 exactly when every rotor turns at hover speed; a
/// collective change (thrust) and a differential one (torque) both count.
inline double rotor_deviation(const Vec4& w, double w_hover) {
  return std::sqrt(0.25 * (w.array() - w_hover).square().sum());
}

/// collision: the clearance to an obstacle became negative; trapped: stalled away from the target
/// in a local minimum of a field with repulsive elements (docs/obstacles.md).
enum class FlightStatus { ok, diverged, undefined_state, integrator_failure, collision, trapped };
/// Every status, in the order of the enumeration.
const std::vector<FlightStatus>& flight_statuses();
const char* to_string(FlightStatus s);
/// to_string's inverse, for rows read back from a study's logs; std::runtime_error("<context>:
/// unknown flight status 'x'") for any other text.
FlightStatus parse_flight_status(const std::string& text, const std::string& context);

/// Station keeping: the distance to the final target from the first arrival there (the first
/// instant within sim.arrive_tol) to the end of the flight.
struct StationKeeping {
  double from_s = 0.0;  // the first arrival (s)
  double mean_m = 0.0;  // time average of the distance over [from_s, t_end] (m); the distance at from_s if equal
  double max_m = 0.0;   // the largest distance over that interval (m)
};

/// The smallest clearance to the obstacles over a flight (docs/obstacles.md): on the chords between
/// accepted positions, with the time located on the chord.
struct MinClearance {
  double m = 0.0;    // clearance (m): |q - c_j| - radius_j - body_radius
  int obstacle = 0;  // 0-based index into obstacles.spheres
  double t_s = 0.0;  // when (s)
};

/// The smallest Riemannian distance d(R, R_k) = sqrt(2) |Log(R^T R_k)| (eq. 3) to the forbidden
/// attitudes over the accepted states.
struct MinForbiddenDistance {
  double rad = 0.0;
  int attitude = 0;  // 0-based index into attitude.forbidden
  double t_s = 0.0;
};

struct Summary {
  FlightStatus status = FlightStatus::ok;
  double t_end = 0.0;        // time of the last state (the time of the stop if not ok)
  std::string reason;        // why it stopped, when not ok
  std::optional<double> time_to_target;  // settling time to the final target (s)
  std::optional<double> first_arrival;   // first time within arrive_tol of the final target (s)
  std::optional<StationKeeping> station_keeping;  // after first_arrival (none without one)
  double final_distance = 0.0;  // (m)
  int targets_reached = 0;      // targets visited (within arrive_tol, or shifted on approach)
  double max_tilt_deg = 0.0;
  double peak_effort = 0.0;        // (rad/s^2)
  double integrated_effort = 0.0;  // int effort dt (rad/s): attitude only, 0 on a level flight
  // int rotor_deviation(w, w_hover) dt (rad/s s = rad): thrust and attitude (docs/metrics.md).
  double integrated_rotor_deviation = 0.0;
  double min_rotor_speed = 0.0, max_rotor_speed = 0.0;  // over realizable instants (rad/s)
  double min_rpm() const { return rad_to_rpm(min_rotor_speed); }
  double max_rpm() const { return rad_to_rpm(max_rotor_speed); }
  bool realizable = true;  // every instant: all w^2 >= 0, w in [w_min, w_max], R33 > 0
  double unrealizable_time = 0.0;  // (s)
  double max_hdot_torque = 0.0;    // |hdot| of eq. (69): size of the rotor-inertia term (N m)
  double max_orthogonality_defect = 0.0;
  // ITAE-like smooth time measure int_0^t_end t |q_t - q| dt (m s^2), trapezoidal over the accepted
  // states: continuous in the gains where time_to_target (a settling time) is piecewise constant.
  double itae = 0.0;
  FlightLimits limits;  // worst-case margins of the rotor band, w^2 >= 0 and R33 > 0 (flight_limits.hpp)
  // Rotor limits (controller.plant = rotors: the speeds were clipped to [w_min, w_max]; ideal:
  // the allocated speeds were outside it, the command acted anyway).
  std::array<double, 4> saturation_time{};  // per rotor (s)
  double max_torque_error = 0.0;  // max |realised - commanded| body torque (N m); 0 on the ideal plant
  double max_thrust_error = 0.0;  // max |realised - commanded| thrust (N); 0 on the ideal plant
  std::string law, plant;         // controller.law, controller.plant
  std::optional<MinClearance> min_clearance;                   // with obstacles only
  std::optional<MinForbiddenDistance> min_forbidden_distance;  // with forbidden attitudes only
  double max_saturation_time() const {
    return *std::max_element(saturation_time.begin(), saturation_time.end());
  }
  /// Settled on the final target with status ok, whatever the saturation (the flight met its
  /// target despite it).
  bool met_target() const { return status == FlightStatus::ok && time_to_target.has_value(); }
  std::size_t steps = 0;
  std::size_t rhs_evals = 0;
  IntegratorStats stats;  // the scheme's counters (rejections, projections, chart switches)
  std::string integrator;
  Vec3 init_rotvec = Vec3::Zero(), init_omega = Vec3::Zero(), init_v = Vec3::Zero();
};

/// The scalar metrics of a Summary by name (the responses of sweeps and optimisations):
/// time_to_target, first_arrival, final_distance, targets_reached, max_tilt_deg, peak_effort,
/// integrated_effort, min_rotor_speed, max_rotor_speed, realizable (0/1), unrealizable_time,
/// max_hdot_torque, max_orthogonality_defect, t_end, ok (1 if status is ok), steps, rhs_evals,
/// saturation_time_1..4, saturation_time (their max), max_torque_error, max_thrust_error,
/// met_target (0/1), itae, band_violation, min_w2, min_r33 (flight_limits.hpp),
/// integrated_rotor_deviation, min_rpm, max_rpm (the rotor speeds' rpm twins), min_clearance (m) and
/// min_forbidden_distance (rad) (empty without obstacles / forbidden attitudes).
const std::vector<std::string>& metric_names();
/// The metric's value (empty for a time that never happened). Throws std::invalid_argument for an
/// unknown name (the message lists the valid ones).
std::optional<double> summary_metric(const Summary& s, const std::string& name);

/// Success of a flight, one definition with named variants (every study says which it reports):
///   met_target                status ok and settled on the final target (time_to_target set),
///                             whatever the saturation: the flight met its target despite it;
///   met_target_within_limits  met_target and realizable (every allocated rotor speed in the band,
///                             w^2 >= 0, R33 > 0 at every instant).
enum class Success { met_target, met_target_within_limits };
bool succeeded(const Summary& s, Success rule);
/// "status ok and settled", "status ok, settled and realizable": the rule in words (outputs).
const char* success_definition(Success rule);
/// "met_target", "met_target_within_limits": the rule's name, as outputs name it (success_rule).
const char* to_string(Success rule);

}  // namespace varp
