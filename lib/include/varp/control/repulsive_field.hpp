// The repulsive half of the double-VARP field (docs/obstacles.md): spherical obstacles in the
// positional potential of VARP_2 and forbidden attitudes in the attitude potential of VARP_1.
// The paper's VARP_1 (eqs. 64-65) and VARP_2 (eqs. 66-67) are attractive only; Section 2
// (eqs. 16-25) gives the general VARP with repulsive elements, written here for R^3 with the
// exponential (Laplacian) sub-potential of eq. (19) on the clearance s_j (model/obstacles.hpp):
//   U(q) = -V2(q_t - q) + sum_j Cr_j lr_j exp(-s_j(q) / lr_j),  V2(eps) = C2 l2 / 2 exp(-|eps|^2 / l2),
// V2 the potential whose gradient is the steering of eq. (67). Its steering vector is
//   f(q) = -grad_q U = C2 exp(-|eps|^2 / l2) eps + sum_j Cr_j exp(-s_j / lr_j) n_j,
//   n_j = (q - c_j) / |q - c_j|,  eps = q_t - q (eq. 62),
// and it replaces eps in tau_2 = [[(R e_z) x f]] (eq. 67) and, through its repulsive part as an
// equivalent displacement f_rep / C2, in the throttle eta = exp(C_eta (eps_z + f_rep,z / C2))
// (eq. 63): a sphere above or below the path must act on the vertical channel, which tilting
// cannot. The forbidden attitudes R_k add V_r(R) = sum_k Cr exp(-d(R, R_k) / lr) (eqs. 17, 19
// with C_a = 0, d of eq. 3) to VARP_1: Wdot gains -L_R grad V_r (eq. 25, so3_varp_gradient).
#pragma once

#include <cmath>
#include <vector>

#include "varp/control/double_varp.hpp"
#include "varp/control/so3_varp.hpp"
#include "varp/model/obstacles.hpp"

namespace varp {

/// The repulsive elements of a VARP law: obstacles (position) and forbidden attitudes (attitude).
struct RepulsiveField {
  std::vector<Sphere> spheres;
  double body_radius_m = 0.0;  // the vehicle's enclosing radius in the clearance (m)
  So3VarpParams forbidden;     // VarpAttitude{R_k, Ca = 0, Cr, lr} each; alpha and mu unused
  /// No repulsive element: the law runs the paper's attractive-only code path, bit for bit.
  bool empty() const { return spheres.empty() && forbidden.attitudes.empty(); }
};

/// The repulsive part of f: sum_j Cr_j exp(-s_j / lr_j) n_j (rad/s^2, world frame); 0 without spheres.
inline Vec3 obstacle_push(const std::vector<Sphere>& spheres, double body_radius_m, const Vec3& q_W) {
  Vec3 f = Vec3::Zero();
  for (const Sphere& o : spheres) {
    const Vec3 r = q_W - o.c_W;
    const double n = r.norm();
    if (!(n > 0.0)) continue;  // at the centre (deep inside) n_j is undefined
    const double s = n - o.radius_m - body_radius_m;
    f += o.Cr * std::exp(-s / o.lr_m) / n * r;
  }
  return f;
}

/// U(q) above (rad^2/s^2 per unit mass scale: m times rad/s^2): the potential whose negative
/// gradient is the steering vector f.
inline double positional_potential(const Gains& g, const std::vector<Sphere>& spheres, double body_radius_m,
                                   const Vec3& q_W, const Vec3& q_t_W) {
  const Vec3 eps = q_t_W - q_W;
  double U = -0.5 * g.C2 * g.l2 * std::exp(-eps.squaredNorm() / g.l2);  // -V2, eq. (66)
  for (const Sphere& o : spheres) U += o.Cr * o.lr_m * std::exp(-clearance(o, body_radius_m, q_W) / o.lr_m);
  return U;
}

/// f = -grad_q U = C2 exp(-|eps|^2 / l2) eps + obstacle_push(q).
inline Vec3 steering_field(const Gains& g, const std::vector<Sphere>& spheres, double body_radius_m,
                           const Vec3& q_W, const Vec3& q_t_W) {
  const Vec3 eps = q_t_W - q_W;
  return g.C2 * std::exp(-eps.squaredNorm() / g.l2) * eps + obstacle_push(spheres, body_radius_m, q_W);
}

/// The command of a VARP law with repulsive elements: the throttle and the angular acceleration
///   eta  = exp(C_eta (steer_z + f_rep,z / C2))                                (eq. 63)
///   Wdot = -mu W + tau_1(R) - L_R grad V_r(R) + [[(R e_z) x f]]               (eqs. 61, 65, 67, 25)
/// with f = C2 exp(-|eps|^2 / l2) steer + f_rep; steer = eps for the paper's law, eps - kv v for
/// double-varp-damped. tau_2's frame as tau2() (the body form applies R^T to f).
struct FieldCommand {
  double eta = 1.0;
  Vec3 Wdot = Vec3::Zero();
};

inline Vec3 tau2_field(const Gains& g, const Mat3& R_WB, const Vec3& eps_W, const Vec3& steer_W,
                       const Vec3& f_rep_W, Tau2Frame frame) {
  const Vec3 f = g.C2 * std::exp(-eps_W.squaredNorm() / g.l2) * steer_W + f_rep_W;
  if (frame == Tau2Frame::world) return R_WB.col(2).cross(f);  // eq. (67) as printed
  return Vec3::UnitZ().cross(R_WB.transpose() * f);
}

inline FieldCommand field_command(const Gains& g, const RepulsiveField& field, const Mat3& R_WB,
                                  const Vec3& W_B, const Vec3& q_W, const Vec3& eps_W, const Vec3& steer_W,
                                  Tau2Frame frame) {
  const Vec3 f_rep = obstacle_push(field.spheres, field.body_radius_m, q_W);
  FieldCommand c;
  c.eta = std::exp(g.Ceta * (steer_W.z() + f_rep.z() / g.C2));
  c.Wdot = -g.mu * W_B + tau1(g, R_WB) - so3_varp_gradient(field.forbidden, R_WB) +
           tau2_field(g, R_WB, eps_W, steer_W, f_rep, frame);
  return c;
}

/// The forbidden attitudes of VARP_1 as SO(3)-VARP elements: R_k = Exp([[rotvec_k]]), C_a = 0.
inline So3VarpParams forbidden_attitudes(const std::vector<Vec3>& rotvecs, double Cr, double lr) {
  So3VarpParams P;
  P.alpha = 0.0;
  for (const Vec3& r : rotvecs) {
    VarpAttitude a;
    a.R = so3::Exp(r);
    a.Ca = 0.0;
    a.Cr = Cr;
    a.lr = lr;
    P.attitudes.push_back(a);
  }
  return P;
}

}  // namespace varp
