// Control laws (controller.law): each computes, from the state, the target and its own reference
// states, the command it wants of the actuators -- a collective thrust and a body torque --
// using its own copy of the vehicle parameters (`model`, which studies may perturb: the plant
// always uses the true ones). Plants (plant_loop.hpp) turn a command into motion:
//   double-varp         eqs. (61)-(69), the paper's law (VarpLaw, kv = 0);
//   double-varp-damped  the R^3-VARP with a velocity term (VarpLaw, kv > 0);
//   so3-varp-full       eq. (36) with its own reference system and error feedback kappa;
//   geometric-se3       Lee-Leok-McClamroch (2010) on SE(3) (geometric_se3.hpp).
//
// A law is a struct with
//   static constexpr int kExtra;          // reference-system states, in the Euclidean part
//   static constexpr bool kNeedsUpright;  // the command is undefined for R33 <= 0 (eq. 52)
//   VehicleParams model;
//   LawCommand command(R, W, q, v, z, q_t, VecN<kExtra>* zdot) const;  // zdot: reference rates
//   VecN<kExtra> initial_extras(W0) const;  // the reference system at t = 0
//   std::string invalid_reason(z) const;      // "" while the reference coordinates are valid
#pragma once

#include <cmath>
#include <string>

#include "varp/allocation.hpp"
#include "varp/double_varp.hpp"
#include "varp/geometric_se3.hpp"
#include "varp/so3.hpp"
#include "varp/state.hpp"
#include "varp/vehicle.hpp"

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

/// double-varp (kv = 0, eqs. 61-69 exactly) and double-varp-damped (kv > 0).
/// Damped variant (the natural fix NOTES.md points to, like the friction -beta v of Levine's
/// eq. 5): the positional potential steers along eps - kv v instead of eps, in tau_2
///   tau_2 = C2 exp(-|eps|^2 / l2) [[(R e_z) x (eps - kv v)]]   (the Gaussian still of |eps|),
/// and the throttle follows the same vector's vertical component,
///   eta = exp(C_eta (eps_z - kv v_z)),
/// so one gain damps both the horizontal channel (which has no velocity feedback otherwise) and
/// the vertical one (undamped without drag: s^2 + g C_eta at Gamma = 0).
struct VarpLaw {
  static constexpr int kExtra = 0;
  static constexpr bool kNeedsUpright = true;
  VehicleParams model;
  Gains gains;
  Tau2Frame tau2_frame = Tau2Frame::world;
  double kv = 0.0;  // (s); 0 = the paper's law

  LawCommand command(const Mat3& R, const Vec3& W, const Vec3& q, const Vec3& v, const VecN<0>&,
                     const Vec3& q_t, VecN<0>* = nullptr) const {
    const Vec3 eps = q_t - q;  // eq. (62)
    LawCommand c;
    c.varp = true;
    if (kv == 0.0) {
      c.eta = throttle(gains, eps);                                 // eq. (63)
      c.Wdot = varp_torques(gains, R, W, eps, tau2_frame).Wdot;    // eq. (61), (65), (67)
    } else {
      const Vec3 steer = eps - kv * v;
      c.eta = std::exp(gains.Ceta * steer.z());
      c.Wdot = -gains.mu * W + tau1(gains, R) + tau2_steer(gains, R, eps, steer, tau2_frame);
    }
    c.base = throttle_base(model, c.eta, R(2, 2));          // eq. (49) with eq. (52)
    c.thrust = c.eta * model.mass * model.g / R(2, 2);      // eq. (52)
    return c;
  }
  VecN<0> initial_extras(const Vec3&) const { return {}; }
  std::string invalid_reason(const VecN<0>&) const { return {}; }
};

/// so3-varp-full: the dynamics-replacement scheme of eqs. (34)-(36) with alpha = 0 (as eq. 61),
/// the reference system (R_m, chi_m) driven by the double-VARP pseudo-torques,
///   R_m' = R_m chi_m,  chi_m' = -mu chi_m + tau_1(R_m) + tau_2(R_m, eps),
/// and the drone (R_s = R, chi_s = [[W]]) driven by eq. (35):
///   tau = D (chi_m' + kappa Log(R_s^T R_m)) D - [Jhat, chi_s^2] - [beta, chi_s] + betadot
///       = J (Wdot_m + kappa e) + W x J W - h x W + hdot,   e = Log(R_s^T R_m),
/// using D [[x]] D = [[J x]]. The reference attitude is carried as the error coordinate e (three
/// Euclidean states, R_m = R_s Exp(e)) with, from (R_s^T R_m)' = (R_s^T R_m) [[W_m - Exp(-e) W_s]],
///   e' = J_r^-1(e) (W_m - Exp(e)^T W_s)   (so3::dexp_inv),
/// and W_m as three more: z = (e, W_m). The thrust is eta M g / R33 of the drone's own tilt.
/// The paper's simplification to eq. (37) is kappa = 0 with the reference started at the drone's
/// state: then e stays 0, W_m = W and the law is double-varp exactly (tests/laws_test.cpp).
/// e is valid for |e| < pi (the principal Log): invalid_reason stops a flight beyond.
struct So3VarpFullLaw {
  static constexpr int kExtra = 6;
  static constexpr bool kNeedsUpright = true;
  VehicleParams model;
  Gains gains;
  Tau2Frame tau2_frame = Tau2Frame::world;
  double kappa = 0.0;  // (1/s^2)

  LawCommand command(const Mat3& R, const Vec3& W, const Vec3& q, const Vec3&, const VecN<6>& z,
                     const Vec3& q_t, VecN<6>* zdot = nullptr) const {
    const Vec3 e = z.head<3>(), Wm = z.tail<3>();
    const Mat3 E = so3::Exp(e);
    const Mat3 Rm = R * E;     // the reference attitude
    const Vec3 eps = q_t - q;  // eq. (62)
    LawCommand c;
    c.varp = true;
    c.eta = throttle(gains, eps);                                     // eq. (63)
    const VarpTorques tq = varp_torques(gains, Rm, Wm, eps, tau2_frame);  // chi_m', eq. (36)
    c.Wdot = tq.Wdot + kappa * e;                                     // eq. (34)
    c.base = throttle_base(model, c.eta, R(2, 2));
    c.thrust = c.eta * model.mass * model.g / R(2, 2);
    if (zdot) {
      zdot->head<3>() = so3::dexp_inv(e, Wm - E.transpose() * W);
      zdot->tail<3>() = tq.Wdot;
    }
    return c;
  }
  /// The reference starts at the drone's state: R_m = R_s (e = 0), W_m = W_s.
  VecN<6> initial_extras(const Vec3& W0) const {
    VecN<6> z = VecN<6>::Zero();
    z.tail<3>() = W0;
    return z;
  }
  std::string invalid_reason(const VecN<6>& z) const {
    const double n = z.head<3>().norm();
    if (n < so3::kPi) return {};
    return "the attitude error to the reference system |Log(R_s^T R_m)| = " + std::to_string(n) +
           " rad reached pi (so3-varp-full: the error coordinate is valid below pi)";
  }
};

/// geometric-se3: Lee, Leok, McClamroch (2010) with a hover set-point (geometric_se3.hpp).
struct GeometricSe3Law {
  static constexpr int kExtra = 0;
  static constexpr bool kNeedsUpright = false;
  VehicleParams model;
  Se3Gains gains;

  LawCommand command(const Mat3& R, const Vec3& W, const Vec3& q, const Vec3& v, const VecN<0>&,
                     const Vec3& q_t, VecN<0>* = nullptr) const {
    const Se3Command s = se3_command(gains, model.mass, model.g, model.inertia(), R, W, q, v, q_t);
    LawCommand c;
    c.varp = false;
    c.tau = s.M;
    c.thrust = s.f;
    c.base = thrust_base(model, s.f);
    c.eta = s.f * R(2, 2) / (model.mass * model.g);
    return c;
  }
  VecN<0> initial_extras(const Vec3&) const { return {}; }
  std::string invalid_reason(const VecN<0>&) const { return {}; }
};

}  // namespace varp
