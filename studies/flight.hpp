// One flight: build the closed loop and initial state from a Config, integrate it with the named
// scheme, compute the physical outputs (eq. 69 torque, rotor speeds, effort) at every step, keep
// the metrics, and stop with a status when the state diverges or becomes undefined.
#pragma once

#include <algorithm>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "config.hpp"
#include "flight_limits.hpp"
#include "varp/closed_loop.hpp"
#include "varp/integrators/options.hpp"
#include "varp/plant.hpp"
#include "varp/state.hpp"

namespace varp {

/// Everything recorded about one instant of a flight (a trajectory.csv row).
struct FlightSample {
  double t = 0.0;
  State x;
  double eta = 1.0;       // throttle, eq. (63)
  double dist = 0.0;      // |q_t - q| (m)
  double tilt_deg = 0.0;  // inclination to vertical (deg)
  double effort = 0.0;    // eq. (50) (rad/s^2)
  Vec3 tau = Vec3::Zero();  // the law's rotor torque, tau_VARP of eq. (69) (N m), body frame
  Vec4 w2 = Vec4::Zero();   // squared rotor speeds, eq. (49) with eta ((rad/s)^2)
  // eq. (70): the allocated speeds (ideal plant; NaN where w^2 < 0), the applied ones (rotors).
  Vec4 rpm = Vec4::Zero();
  // Not in trajectory.csv (its columns are fixed): the rotors plant's realised values.
  double thrust_cmd = 0.0, thrust_real = 0.0;             // (N)
  Vec3 net_cmd = Vec3::Zero(), net_real = Vec3::Zero();   // torque balance (N m), plant_loop.hpp; 0 (ideal)
  std::array<bool, 4> saturated{};                        // rotor i clipped to the band
  int target_index = 0;
  Vec3 target = Vec3::Zero();
};

/// Receives the recorded rows (every sim.record_every steps, and the last state).
class TrajectorySink {
 public:
  virtual ~TrajectorySink() = default;
  virtual void row(const FlightSample& s) = 0;
};

enum class FlightStatus { ok, diverged, undefined_state, integrator_failure };
const char* to_string(FlightStatus s);

struct Summary {
  FlightStatus status = FlightStatus::ok;
  double t_end = 0.0;        // time of the last state (the time of the stop if not ok)
  std::string reason;        // why it stopped, when not ok
  std::optional<double> time_to_target;  // settling time to the final target (s)
  std::optional<double> first_arrival;   // first time within arrive_tol of the final target (s)
  double final_distance = 0.0;  // (m)
  int targets_reached = 0;      // targets visited (within arrive_tol, or shifted on approach)
  double max_tilt_deg = 0.0;
  double peak_effort = 0.0;        // (rad/s^2)
  double integrated_effort = 0.0;  // int effort dt (rad/s)
  double min_rotor_speed = 0.0, max_rotor_speed = 0.0;  // over realizable instants (rad/s)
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
/// met_target (0/1), itae, band_violation, min_w2, min_r33 (flight_limits.hpp).
const std::vector<std::string>& metric_names();
/// The metric's value (empty for a time that never happened). Throws std::invalid_argument for an
/// unknown name (the message lists the valid ones).
std::optional<double> summary_metric(const Summary& s, const std::string& name);

/// Names accepted by sim.integrator.
const std::vector<std::string>& integrator_names();

/// The integrator options of sim.* (dt, rtol, atol, dt_max, dt_min, psi_max).
IntegratorOptions integrator_options(const SimOptions& sim);

/// The closed loop of cfg (targets, impulses with their durations resolved).
DoubleVarpLoop make_loop(const Config& cfg);

/// Initial state of cfg (init.*), with random initial conditions drawn from sim.seed when
/// init.random is set.
State initial_state(const Config& cfg);

/// Why the flight of cfg measures nothing ("" if it measures something): its initial state is an
/// equilibrium of its closed loop (the vector field is exactly 0 at t = 0) and nothing changes the
/// field later (no impulses, no further targets). The default configuration is such a flight: the
/// drone starts at rest, level, at its target. Studies refuse it (their results would be zeros).
std::string trivial_flight_reason(const Config& cfg);

/// Run the flight: the system of cfg's law and plant (systems.hpp). Precondition: validate(cfg)
/// passed.
Summary run_flight(const Config& cfg, TrajectorySink* sink = nullptr);

}  // namespace varp
