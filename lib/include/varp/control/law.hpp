// What a control law asks of the actuators (LawCommand) and the contract every law meets.
// Plants (varp/loops/) turn a command into motion; the laws are in varp/control/*_law.hpp:
//   double-varp, double-varp-damped   varp_law.hpp           (eqs. 61-69; kv > 0: velocity term)
//   so3-varp-full                     so3_varp_full_law.hpp  (eq. 36 with its reference system)
//   geometric-se3                     geometric_se3_law.hpp  (Lee, Leok, McClamroch 2010)
//
// A law is a struct with
//   static constexpr int kExtra;          // reference-system states, in the Euclidean part
//   static constexpr bool kNeedsUpright;  // the command is undefined for R33 <= 0 (eq. 52)
//   VehicleParams model;                  // the controller's copy of the vehicle parameters
//   LawCommand command(R, W, q, v, z, q_t, VecN<kExtra>* zdot) const;  // zdot: reference rates
//   VecN<kExtra> initial_extras(W0) const;   // the reference system at t = 0
//   std::string invalid_reason(z) const;     // "" while the reference coordinates are valid
// computing, from the state, the target and its own reference states, the collective thrust and
// body torque it wants, with its own model parameters (which studies may perturb: the plant always
// uses the true ones).
#pragma once

#include <string>

#include "varp/control/double_varp.hpp"
#include "varp/lie/lie_state.hpp"
#include "varp/model/vehicle.hpp"

namespace varp {

/// What a law asks of the actuators at one instant (computed with the model parameters).
struct LawCommand {
  double thrust = 0.0;  // collective thrust along R e_z (N)
  double base = 0.0;    // per-rotor squared speed of that thrust with the model's b ((rad/s)^2),
                        // the base term of eq. (49): thrust = 2 b base
  double eta = 1.0;     // throttle: thrust = eta M g / R33 (eq. 52; for geometric-se3 the same ratio)
  bool varp = false;    // the torque is eq. (69): tau_varp(model, Wdot, W, h, hdot)
  Vec3 Wdot = Vec3::Zero();  // VARP laws: the commanded angular acceleration (rad/s^2), eq. (61)
  Vec3 tau = Vec3::Zero();   // other laws: the body torque (N m), independent of the rotors
};

/// The body torque of a command (N m) given the controller's rotor momentum h and its rate hdot
/// (body frame): eq. (69) for the VARP laws, the law's own torque otherwise (which ignores them).
inline Vec3 command_torque(const VehicleParams& model, const LawCommand& c, const Vec3& W,
                           const Vec3& h, const Vec3& hdot) {
  return c.varp ? tau_varp(model, c.Wdot, W, h, hdot) : c.tau;
}

}  // namespace varp
