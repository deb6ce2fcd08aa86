// The quadcopter plant, eq. (26), driven by rotor speeds w = (w1, w2, w3, w4) (rad/s).
// Written in the paper's matrix form on so(3); docs/model.md shows it equals the body-frame Euler
// equation J Wdot = -W x JW + h x W - hdot + tau, which the tests check.
#pragma once

#include <Eigen/Core>

#include "varp/lie/so3.hpp"
#include "varp/model/vehicle.hpp"

namespace varp {


/// Jhat_q = 1/2 tr(J) I - J, the non-standard inertia matrix (kg m^2) (the paper's ref. [32]; docs/model.md).
inline Mat3 inertia_hat(const VehicleParams& p) {
  const Vec3 J = p.inertia();
  return (0.5 * J.sum() * Vec3::Ones() - J).asDiagonal();
}

/// D of eq. (27): diag(sqrt(JyJz/Jx), sqrt(JxJz/Jy), sqrt(JxJy/Jz)), so that D [[x]] D = [[J x]].
inline Vec3 inertia_D(const VehicleParams& p) {
  return Vec3(std::sqrt(p.Jy * p.Jz / p.Jx), std::sqrt(p.Jx * p.Jz / p.Jy),
              std::sqrt(p.Jx * p.Jy / p.Jz));
}

/// Rotor torque tau (N m, body frame) of eq. (26)/(39): roll and pitch b r (w4^2 - w2^2),
/// b r (w3^2 - w1^2) (no 1/2, as written), yaw gamma (-w1^2 + w2^2 - w3^2 + w4^2).
inline Vec3 rotor_torque(const VehicleParams& p, const Vec4& w) {
  const Vec4 w2 = w.cwiseProduct(w);
  return Vec3(p.b * p.r * (w2[3] - w2[1]), p.b * p.r * (w2[2] - w2[0]),
              p.gamma * (-w2[0] + w2[1] - w2[2] + w2[3]));
}

/// Collective thrust 1/2 b sum(w_i^2) (N), eq. (26) (with the 1/2, as written).
inline double rotor_thrust(const VehicleParams& p, const Vec4& w) {
  return 0.5 * p.b * w.squaredNorm();
}

/// Rotor angular momentum h (kg m^2/s, body frame), beta = [[h]] = (-w1+w2-w3+w4) J_R chi_z,
/// eq. (26) (p.rotor_spin = paper), or its opposite (physical, see RotorSpin in vehicle.hpp).
inline Vec3 rotor_momentum(const VehicleParams& p, const Vec4& w) {
  const double h = p.JR * (-w[0] + w[1] - w[2] + w[3]);
  return Vec3(0.0, 0.0, p.rotor_spin == RotorSpin::paper ? h : -h);
}

/// Plant derivatives of eq. (26): chidot (as a vector Wdot) and vdot, in matrix form:
///   chidot = D^-1 ([Jhat, chi^2] + [beta, chi] - betadot + tau) D^-1,
///   vdot   = 1/2 b/M sum(w^2) R e_z - g e_z - Gamma v / M + F_ext / M   (eq. (71) adds F_ext).
/// wdot (rad/s^2) gives betadot. The Sylvester form D^-1 X D^-1 is applied entrywise.
struct PlantRates {
  Vec3 Wdot;  // (rad/s^2), body frame
  Vec3 vdot;  // (m/s^2), world frame
};

inline PlantRates plant_rates(const VehicleParams& p, const Mat3& R_WB, const Vec3& W_B,
                              const Vec3& v_W, const Vec4& w, const Vec4& wdot,
                              const Vec3& F_ext_W = Vec3::Zero()) {
  const Mat3 chi = so3::hat(W_B);
  const Mat3 Jh = inertia_hat(p);
  const Mat3 chi2 = chi * chi;
  const Mat3 beta = so3::hat(rotor_momentum(p, w));
  const Mat3 betadot = so3::hat(rotor_momentum(p, wdot));
  const Mat3 tau = so3::hat(rotor_torque(p, w));
  const Mat3 M = (Jh * chi2 - chi2 * Jh) + (beta * chi - chi * beta) - betadot + tau;  // eq. (26)
  const Vec3 Dinv = inertia_D(p).cwiseInverse();
  const Mat3 chidot = Dinv.asDiagonal() * M * Dinv.asDiagonal();  // D^-1 (.) D^-1, eq. (26)
  PlantRates out;
  out.Wdot = so3::vee(chidot);
  out.vdot = (rotor_thrust(p, w) / p.mass) * R_WB.col(2) - p.g * Vec3::UnitZ() -
             p.drag.cwiseProduct(v_W) / p.mass + F_ext_W / p.mass;  // eq. (26), (71)
  return out;
}

}  // namespace varp
