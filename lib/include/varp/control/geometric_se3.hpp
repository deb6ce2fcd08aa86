// The geometric tracking controller on SE(3) of
//   T. Lee, M. Leok, N. H. McClamroch, "Geometric tracking control of a quadrotor UAV on SE(3)",
//   49th IEEE Conference on Decision and Control (CDC), 2010, pp. 5420-5425 (eqs. 15-16, 19-21
//   there), doi:10.1109/CDC.2010.5717652,
// the standard Lie-group quadrotor controller, as a comparison law for the double-VARP
// (controller.law = geometric-se3). Adapted to this toolkit's conventions:
//  - z up (the paper has z down): the thrust f acts along +R e_z and gravity along -e_z, so the
//    desired force is A = -kx e_x - kv e_v + m g e_z + m xdd_d and f = A . R e_z;
//  - a hover set-point: x_d = q_t (the current target), xdot_d = xdd_d = 0, desired heading
//    b1c = e_x (yaw 0), zero angular-velocity feed-forward W_d = Wdot_d = 0;
//  - R = R_WB, W the body angular velocity (as Lee et al.).
// Then b3d = A / |A|, b2d = b3d x b1c / |b3d x b1c|, R_d = [b2d x b3d, b2d, b3d],
//   e_R = 1/2 vee(R_d^T R - R^T R_d),  e_W = W - R^T R_d W_d = W,
//   M = -kR e_R - kW e_W + W x J W   (the feed-forward terms of W_d vanish).
// Lee et al. prove almost-global exponential attractiveness of the attitude loop (initial attitude
// errors below 180 deg): it recovers from large tilts, unlike a law defined only for R33 > 0.
#pragma once

#include <cmath>

#include "varp/control/se3_gains.hpp"
#include "varp/lie/so3.hpp"
#include "varp/model/vehicle.hpp"

namespace varp {

/// The command of the geometric controller: thrust f (N, along R e_z), body torque M (N m), the
/// desired attitude R_d and the attitude error e_R.
struct Se3Command {
  double f = 0.0;
  Vec3 M = Vec3::Zero();
  Mat3 Rd = Mat3::Identity();
  Vec3 eR = Vec3::Zero();
};

/// The desired body z axis b3d = A / |A| and heading: R_d with b1c = e_x. Degenerate cases (not in
/// Lee et al., who assume them away): |A| = 0 (a free-fall command) takes b3d = e_z; b3d parallel
/// to e_x takes b1c = e_y instead.
inline Mat3 se3_desired_attitude(const Vec3& A) {
  const double n = A.norm();
  const Vec3 b3 = n > 0.0 ? Vec3(A / n) : Vec3::UnitZ();
  Vec3 c = b3.cross(Vec3::UnitX());
  if (c.squaredNorm() < 1e-20) c = b3.cross(Vec3::UnitY());
  const Vec3 b2 = c.normalized();
  Mat3 Rd;
  Rd.col(0) = b2.cross(b3);
  Rd.col(1) = b2;
  Rd.col(2) = b3;
  return Rd;
}

/// Lee et al. (2010), eqs. (15)-(16) and (19)-(21), z up, hover set-point q_t, W_d = 0.
/// m, g, J: the controller's (model) mass, gravity and inertia.
inline Se3Command se3_command(const Se3Gains& k, double m, double g, const Vec3& J, const Mat3& R,
                              const Vec3& W, const Vec3& q, const Vec3& v, const Vec3& q_t) {
  Se3Command c;
  const Vec3 ex = q - q_t, ev = v;                                   // position, velocity errors
  const Vec3 A = -k.kx * ex - k.kv * ev + m * g * Vec3::UnitZ();     // desired force (xdd_d = 0)
  c.f = A.dot(R.col(2));                                             // f = A . R e_z
  c.Rd = se3_desired_attitude(A);
  c.eR = 0.5 * so3::vee(c.Rd.transpose() * R - R.transpose() * c.Rd);  // e_R
  const Vec3 eW = W;                                                 // e_W with W_d = 0
  c.M = -k.kR * c.eR - k.kW * eW + W.cross(J.cwiseProduct(W));       // M
  return c;
}

}  // namespace varp
