// Vehicle parameters: Table 1 of the paper (OS4 Mini-VTOL) plus the assumptions the paper leaves
// open (drag Gamma, rotor band). Every default is written here once; docs/assumptions.md repeats
// them with the reasons (docs/assumptions.md).
#pragma once

#include <cmath>

#include "varp/lie/types.hpp"

namespace varp {

/// Spin directions of the rotors in the rotor momentum h (plant.hpp). `paper`: eq. (26) as written,
/// h = J_R (-w1 + w2 - w3 + w4) e_z, with the yaw torque gamma (-w1^2 + w2^2 - w3^2 + w4^2). In
/// that pairing a rotor's drag torque on the body and the reaction of its spin-up have opposite
/// signs, which is not physical (a motor pushes rotor and body apart both when it overcomes drag
/// and when it accelerates: both act on the body opposite to the rotor's spin). `physical`:
/// h = -J_R (-w1 + w2 - w3 + w4) e_z, the momentum consistent with the yaw torque's signs. Only
/// the rotors plant with motor dynamics feels the difference in its motion (the reaction torque
/// -hdot); the ideal plant's report of eq. (69)'s torque changes too. See docs/plants-and-laws.md.
enum class RotorSpin { paper, physical };

struct VehicleParams {
  double mass = 0.650;    // M_q (kg), Table 1
  double Jx = 7.5e-3;     // (kg m^2), Table 1
  double Jy = 7.5e-3;     // (kg m^2), Table 1
  double Jz = 1.3e-2;     // (kg m^2), Table 1
  double b = 3.13e-5;     // thrust coefficient (N s^2), Table 1
  double gamma = 7.5e-7;  // rotor drag coefficient (N m s^2), Table 1
  double JR = 6e-5;       // rotor inertia (kg m^2), Table 1
  double r = 0.23;        // arm length (m), Table 1
  double g = 9.81;        // gravitational acceleration (m/s^2), Table 1
  // Assumption (docs/assumptions.md): translational drag Gamma = diag(0.1, 0.1, 0.15) (kg/s); Table 1 has
  // no value. Hover stability of the paper's law depends on it (docs/studies/stability.md).
  Vec3 drag = Vec3(0.1, 0.1, 0.15);
  // Assumption: rotor band [w_min, w_max] (rad/s). Props do not reverse and ESCs idle, so
  // w_min = 100 rad/s (955 rpm, ~10% of hover thrust); w_max = 500 rad/s (4775 rpm) gives a
  // thrust-to-weight ratio (500/319.2)^2 = 2.45, typical of small quadrotors (2 to 3).
  double w_min = 100.0;
  double w_max = 500.0;
  // Assumption (docs/assumptions.md): first-order motor time constant (s) of the rotors plant
  // (controller.plant = rotors): wdot = (w_cmd - w) / motor_tau; 0 = instantaneous motors.
  // 0.05 s is a common value in simulators. The idealised plant (the default,
  // eq. 68) has no motors and ignores it.
  double motor_tau = 0.05;
  // Decision: the physical pairing (RotorSpin). Eq. (26) as written pairs a rotor's drag torque
  // and the reaction of its spin-up with opposite signs; on the rotors plant with any motor lag
  // that puts a right-half-plane zero (+8 rad/s at hover) into yaw and every law's hover is
  // linearly unstable (the standard geometric controller tips over). On the ideal plant the choice
  // moves no state (h does not enter eq. 68) and only flips the h x W and hdot terms of the
  // reported torque of eq. (69). `paper` reproduces eq. (26) as written; the report shows the
  // catalog's effort and rotor speeds under both.
  RotorSpin rotor_spin = RotorSpin::physical;
  // Assumption (docs/assumptions.md): the radius of the sphere that encloses the vehicle (m), for
  // the clearance to obstacles (docs/obstacles.md): the arm r = 0.23 m (Table 1) plus a rotor
  // radius of 0.10 m (an 8-inch propeller; the paper gives no propeller size).
  double body_radius = 0.33;

  Vec3 inertia() const { return Vec3(Jx, Jy, Jz); }  // diag(J) (kg m^2)
  /// Hover speed w_ss = sqrt(M g / (2 b)), eq. (38): 319.2 rad/s = 3048 rpm for Table 1.
  double hover_speed() const { return std::sqrt(mass * g / (2.0 * b)); }
};

/// rad/s to revolutions per minute, eq. (70).
inline constexpr double rad_to_rpm(double w) { return 30.0 / so3::kPi * w; }

}  // namespace varp
