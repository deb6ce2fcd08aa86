// so3-varp-full: eq. (36), the dynamics replacement with its own reference system (law.hpp).
#pragma once

#include <cmath>
#include <string>

#include "varp/control/law.hpp"
#include "varp/model/allocation.hpp"
#include "varp/control/double_varp.hpp"
#include "varp/control/repulsive_field.hpp"
#include "varp/lie/so3.hpp"

namespace varp {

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
/// state: then e stays 0, W_m = W and the law is double-varp exactly (tests/control/laws_test.cpp).
/// e is valid for |e| < pi (the principal Log): invalid_reason stops a flight beyond.
/// With repulsive elements (repulsive_field.hpp) the reference system is driven by the full field:
/// chi_m' = -mu chi_m + tau_1(R_m) - L_R grad V_r(R_m) + [[(R_m e_z) x f]], and the throttle is
/// that of the field (f of the drone's position); without any, the code path above, bit for bit.
struct So3VarpFullLaw {
  static constexpr int kExtra = 6;
  static constexpr bool kNeedsUpright = true;
  VehicleParams model;
  Gains gains;
  Tau2Frame tau2_frame = Tau2Frame::world;
  double kappa = 0.0;  // (1/s^2)
  RepulsiveField field;  // obstacles and forbidden attitudes (docs/obstacles.md); empty = none

  LawCommand command(const Mat3& R, const Vec3& W, const Vec3& q, const Vec3&, const VecN<6>& z,
                     const Vec3& q_t, VecN<6>* zdot = nullptr) const {
    const Vec3 e = z.head<3>(), Wm = z.tail<3>();
    const Mat3 E = so3::Exp(e);
    const Mat3 Rm = R * E;     // the reference attitude
    const Vec3 eps = q_t - q;  // eq. (62)
    LawCommand c;
    c.varp = true;
    Vec3 Wdot_m;
    if (field.empty()) {
      c.eta = throttle(gains, eps);                                     // eq. (63)
      Wdot_m = varp_torques(gains, Rm, Wm, eps, tau2_frame).Wdot;       // chi_m', eq. (36)
    } else {
      const FieldCommand fc = field_command(gains, field, Rm, Wm, q, eps, eps, tau2_frame);
      c.eta = fc.eta;
      Wdot_m = fc.Wdot;
    }
    c.Wdot = Wdot_m + kappa * e;                                      // eq. (34)
    c.base = throttle_base(model, c.eta, R(2, 2));
    c.thrust = c.eta * model.mass * model.g / R(2, 2);
    if (zdot) {
      zdot->head<3>() = so3::dexp_inv(e, Wm - E.transpose() * W);
      zdot->tail<3>() = Wdot_m;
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

}  // namespace varp
