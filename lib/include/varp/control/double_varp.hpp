// Double-VARP control, eqs. (61)-(69): attitude stabilisation VARP_1 (eq. 65), positional
// steering VARP_2 (eq. 67), vertical throttle (eq. 63), the idealised closed loop (eq. 68) and the
// physical torque the rotors must produce (eq. 69).
#pragma once

#include <cmath>

#include "varp/lie/so3.hpp"
#include "varp/model/vehicle.hpp"

namespace varp {

/// Frame of the positional pseudo-torque tau_2 (docs/paper-gaps.md): `world` is eq. (67) as printed
/// (a world-frame cross product added to a body-frame chidot); `body` is the frame-consistent
/// R^T [[(R e_z) x eps]] R = [[e_z x (R^T eps)]]. They agree only at R = I.
enum class Tau2Frame { world, body };

/// Gains of eqs. (63), (65), (67), (61). The paper's were lost (docs/paper-gaps.md). Defaults: the catalog's
/// gain set 1, found by a grid search over (C1, mu, C2, l2, Ceta) for which every catalog flight and
/// 20 random-initial-condition flights settle with rotor speeds inside the band, choosing a
/// moderate point of the feasible set (docs/paper-gaps.md). The softer set used to check the paper's hover data is C1 = 2,
/// C2 = 0.005 (other values equal).
struct Gains {
  double C1 = 4.0;     // attitude attraction (1/s^2), eq. (65)
  double l1 = 1.0;     // attitude Gaussian width (rad^2), eq. (65)
  double C2 = 0.02;    // positional steering (1/(m s^2)), eq. (67)
  double l2 = 50.0;    // positional Gaussian width (m^2), eq. (67)
  double Ceta = 0.1;   // throttle sensitivity (1/m), eq. (63)
  double mu = 0.5;     // angular friction (1/s), eq. (61)
  // Extensions (controller.law, laws.hpp); the paper's law uses neither.
  // double-varp-damped: velocity term of the positional potential's steering vector eps - kv v
  // (s). Default 4 s: at hover with Gamma = 0 and the other defaults the linearised horizontal
  // channel s^4 + mu s^3 + C1 s^2 + C2 g kv s + C2 g is Hurwitz for kv in (0.13, 10) s, its
  // abscissa is about -0.10 (+0.003 at kv = 0, the paper's law), and the vertical channel
  // s^2 + g Ceta kv s + g Ceta is overdamped (abscissa -0.27); see docs/plants-and-laws.md.
  double kv = 4.0;
  // so3-varp-full: error feedback gain kappa of eq. (35)-(36) (1/s^2). Eq. (36) feeds back the
  // attitude error only: the drone's error to its reference obeys e'' = -kappa e (undamped, at
  // sqrt(kappa) rad/s) wherever the drone cannot follow the reference exactly, and a motor lag tau
  // makes it grow at about kappa tau / 2. Default 1: a weak pull (1 rad/s) that keeps the drift of
  // kappa = 0 bounded while that growth stays small (docs/plants-and-laws.md).
  double kappa = 1.0;
};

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
