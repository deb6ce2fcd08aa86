// Double-VARP control, eqs. (61)-(69): attitude stabilisation VARP_1 (eq. 65), positional
// steering VARP_2 (eq. 67), vertical throttle (eq. 63), the idealised closed loop (eq. 68) and the
// physical torque the rotors must produce (eq. 69).
#pragma once

#include <cmath>

#include "varp/control/varp_gains.hpp"
#include "varp/lie/so3.hpp"
#include "varp/model/vehicle.hpp"

namespace varp {

/// Throttle eta = exp(C_eta eps_z), eq. (63).
inline double throttle(const Gains& g, const Vec3& eps_W) { return std::exp(g.Ceta * eps_W.z()); }

/// tau_1 = -C1 exp(-||Log R||_F^2 / l1) Log R, eq. (65), with ||Log R||_F^2 = 2 |Log R|^2.
inline Vec3 tau1(const Gains& g, const Mat3& R_WB) {
  const Vec3 L = so3::Log(R_WB);
  return -g.C1 * std::exp(-2.0 * L.squaredNorm() / g.l1) * L;
}

/// tau_2 = C2 exp(-|eps|^2 / l2) [[(R e_z) x eps]], eq. (67), eps = q_t - q (eq. 62), in the
/// chosen frame (see Tau2Frame).
inline Vec3 tau2(const Gains& g, const Mat3& R_WB, const Vec3& eps_W, Tau2Frame frame) {
  const double k = g.C2 * std::exp(-eps_W.squaredNorm() / g.l2);
  if (frame == Tau2Frame::world) return k * R_WB.col(2).cross(eps_W);  // eq. (67) as printed
  return k * Vec3::UnitZ().cross(R_WB.transpose() * eps_W);  // body form, docs/paper-gaps.md
}

/// tau_2 with a steering vector other than eps: C2 exp(-|eps|^2 / l2) [[(R e_z) x steer]] (the
/// Gaussian still of the position error eps). steer = eps is eq. (67); the damped variant
/// (double-varp-damped) steers along eps - kv v.
inline Vec3 tau2_steer(const Gains& g, const Mat3& R_WB, const Vec3& eps_W, const Vec3& steer_W,
                       Tau2Frame frame) {
  const double k = g.C2 * std::exp(-eps_W.squaredNorm() / g.l2);
  if (frame == Tau2Frame::world) return k * R_WB.col(2).cross(steer_W);
  return k * Vec3::UnitZ().cross(R_WB.transpose() * steer_W);
}

/// The three pseudo-torques, and the closed loop's angular acceleration
/// chidot = -mu chi + tau_1 + tau_2 (eq. 61, 68).
struct VarpTorques {
  Vec3 tau1, tau2;  // (rad/s^2), pseudo-torques in the algebra
  Vec3 Wdot;        // (rad/s^2)
};

inline VarpTorques varp_torques(const Gains& g, const Mat3& R_WB, const Vec3& W_B,
                                const Vec3& eps_W, Tau2Frame frame) {
  VarpTorques t;
  t.tau1 = tau1(g, R_WB);
  t.tau2 = tau2(g, R_WB, eps_W, frame);
  t.Wdot = -g.mu * W_B + t.tau1 + t.tau2;  // eq. (61)
  return t;
}

/// Translational acceleration of the closed loop, eq. (61)/(68)/(71):
///   vdot = g (eta R e_z / (e_z^T R e_z) - e_z) - Gamma v / M + F_ext / M.
/// Undefined for R33 <= 0 (the caller checks; see `is_upright`).
inline Vec3 closed_loop_vdot(const VehicleParams& p, double eta, const Mat3& R_WB,
                             const Vec3& v_W, const Vec3& F_ext_W) {
  return p.g * (eta / R_WB(2, 2) * R_WB.col(2) - Vec3::UnitZ()) - p.drag.cwiseProduct(v_W) / p.mass +
         F_ext_W / p.mass;
}

/// e_z^T R e_z > 0: the thrust has an upward component and eq. (52) is defined.
inline bool is_upright(const Mat3& R_WB) { return R_WB(2, 2) > 0.0; }

/// Physical torque of eq. (69) (N m, body frame), in vector form:
///   tau_VARP = -mu D chi D + D tau1 D + D tau2 D - [Jhat, chi^2] - [beta, chi] + betadot
///            = J (-mu W + tau1 + tau2) + W x J W - h x W + hdot,
/// using D [[x]] D = [[J x]], [Jhat, chi^2] = -[[W x J W]], [beta, chi] = [[h x W]] (docs/model.md).
/// h, hdot: rotor angular momentum and its rate (kg m^2/s, kg m^2/s^2), beta = [[h]].
inline Vec3 tau_varp(const VehicleParams& p, const Vec3& Wdot_cmd, const Vec3& W_B, const Vec3& h,
                     const Vec3& hdot) {
  const Vec3 J = p.inertia();
  return J.cwiseProduct(Wdot_cmd) + W_B.cross(J.cwiseProduct(W_B)) - h.cross(W_B) + hdot;
}

/// Control effort eq. (50): eps = 1/2 sqrt(<u, u>), u = D^-1 tau D^-1 = [[J^-1 tau]], so
/// eps = 1/2 sqrt(2) |J^-1 tau| (rad/s^2).
inline double control_effort(const VehicleParams& p, const Vec3& tau_B) {
  return 0.5 * std::sqrt(2.0) * tau_B.cwiseQuotient(p.inertia()).norm();
}

/// Inclination to vertical theta = acos(e_z^T R e_z) (rad), Section 3.3, computed as
/// atan2(|(R13, R23)|, R33), the same angle without acos' loss of digits near 0.
inline double inclination(const Mat3& R_WB) {
  return std::atan2(std::hypot(R_WB(0, 2), R_WB(1, 2)), R_WB(2, 2));
}

}  // namespace varp
