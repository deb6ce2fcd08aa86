// The repulsion that reaches the hover point (docs/obstacles.md, "The repulsion at hover"). Hover
// at the target, level (R e_z = e_z), is an equilibrium of a VARP law only where its repulsive
// elements do not push there. A push is measured as the displacement of the position the law needs
// to balance it, in metres: the measure of the trapped check and of the throttle.
//  - Spheres: |f_rep(q_t)| / C2 (repulsive_field.hpp).
//  - A forbidden attitude R_k, at the level attitude nearest to it: its push there is
//      |L_R grad V_r| = Cr / (sqrt2 lr) exp(-d_l / lr)     (so3_varp_gradient, |Log| = d / sqrt2)
//    with d_l its distance to level (level_distance_rad). At level tau_2 = [[e_z x f]] (eq. 67)
//    balances the horizontal push with |f| = C2 G |eps_h|, so the position settles
//    |eps_h| = push / (C2 G) >= push / C2 off the target.
// Either is refused when it exceeds kHoverPushFraction * sim.arrive_tol: a flight could then not
// settle within its arrival tolerance, and hover at the target is not the law's equilibrium.
#pragma once

#include <algorithm>
#include <cmath>

#include "varp/lie/so3.hpp"

namespace varp {

/// The largest push at hover accepted, as a fraction of sim.arrive_tol (equivalent metres).
inline constexpr double kHoverPushFraction = 0.5;

/// The distance of eq. (3), d = sqrt2 |Log(R_l^T R_k)|, from R_k = Exp([[rotvec]]) to the nearest
/// level attitude R_l = Exp(psi e_z) (min over psi): sqrt2 times the tilt beta of R_k, the angle
/// between R_k e_z and e_z. A rotation by theta moves every vector by at most theta, and
/// R_l^T R_k moves e_z by beta, so d >= sqrt2 beta; the swing-twist split R_k = Exp(a e_z) S, with
/// S a rotation by beta about a horizontal axis, reaches it at psi = a.
inline double level_distance_rad(const Vec3& rotvec) {
  const Vec3 z = so3::Exp(rotvec).col(2);
  return std::sqrt(2.0) * std::atan2(std::hypot(z.x(), z.y()), z.z());
}

/// |L_R grad V_r| of one forbidden attitude at distance d (rad^2/s^2 per rad: the rad/s^2 of
/// Wdot): Cr / (sqrt2 lr) exp(-d / lr).
inline double forbidden_push(double Cr, double lr, double d) {
  return Cr / (std::sqrt(2.0) * lr) * std::exp(-d / lr);
}

/// The distance to level below which a forbidden attitude (Cr, lr) pushes the hover by more than
/// kHoverPushFraction * arrive_tol: forbidden_push(Cr, lr, d) / C2 = kHoverPushFraction arrive_tol
/// at d = lr ln(Cr / (sqrt2 lr C2 kHoverPushFraction arrive_tol)); -inf for Cr = 0.
inline double forbidden_level_threshold_rad(double Cr, double lr, double C2, double arrive_tol) {
  return lr * std::log(Cr / (std::sqrt(2.0) * lr * C2 * kHoverPushFraction * arrive_tol));
}

}  // namespace varp
