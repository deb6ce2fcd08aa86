// One flight: build the closed loop and initial state from a Config, integrate it with the named
// scheme, compute the physical outputs (eq. 69 torque, rotor speeds, effort) at every step, keep
// the metrics, and stop with a status when the state diverges or becomes undefined.
#pragma once

#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/sim/summary.hpp"
#include "varp/integrators/options.hpp"
#include "varp/lie/types.hpp"
#include "varp/model/disturbance.hpp"
#include "varp/model/quadcopter_state.hpp"
#include "varp/model/targets.hpp"
#include "varp/model/wind.hpp"

namespace varp {

struct DoubleVarpLoop;  // varp/loops/double_varp_loop.hpp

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
  // With obstacles: the smallest clearance min_j |q - c_j| - radius_j - body_radius (m) at this
  // instant (trajectory.csv's clearance column); +inf without obstacles.
  double clearance = std::numeric_limits<double>::infinity();
};

/// Receives the recorded rows (every sim.record_every steps, and the last state).
class TrajectorySink {
 public:
  virtual ~TrajectorySink() = default;
  virtual void row(const FlightSample& s) = 0;
};

/// Names accepted by sim.integrator.
const std::vector<std::string>& integrator_names();

/// The integrator options of sim.* (dt, rtol, atol, dt_max, dt_min, psi_max).
IntegratorOptions integrator_options(const SimOptions& sim);

/// What a flight meets besides its law and plant: the targets (with the timed shifts drawn from
/// sim.seed) and the impulses (with the random ones and the durations resolved, eq. 72), and the
/// wind (with its turbulence realised from derive_seed(sim.seed, 4), covering [0, sim.tf]).
struct FlightEnvironment {
  TargetSchedule targets;
  std::vector<Impulse> impulses;
  Wind wind;
};
/// The wind of cfg: wind.mean and, with turbulence, one Dryden realisation on the grid
/// wind.grid_dt over [0, sim.tf + kWindMargin].
Wind flight_wind(const Config& cfg);
/// How far past sim.tf the turbulence is realised (s): adaptive schemes may evaluate a little
/// beyond their end point.
constexpr double kWindMargin = 1.0;
FlightEnvironment flight_environment(const Config& cfg);

/// The paper's closed loop eq. (68) of cfg (vehicle, gains, tau2 frame, environment): the reference
/// the ideal plant's double-varp equals bit for bit (tests), whatever cfg's law and plant.
DoubleVarpLoop make_double_varp_loop(const Config& cfg);

/// Initial state of cfg (init.*), with random initial conditions drawn from sim.seed when
/// init.random is set.
State initial_state(const Config& cfg);

/// Why the flight of cfg measures nothing ("" if it measures something): its initial state is an
/// equilibrium of its closed loop (the vector field is exactly 0 at t = 0) and nothing changes the
/// field later (no impulses, no further targets). The default configuration is such a flight: the
/// drone starts at rest, level, at its target. Studies refuse it (their results would be zeros).
std::string trivial_flight_reason(const Config& cfg);

/// Run the flight: the system of cfg's law and plant (make_system). Precondition: validate(cfg)
/// passed.
Summary run_flight(const Config& cfg, TrajectorySink* sink = nullptr);

}  // namespace varp
