// SO(3)-VARP: virtual attractive-repulsive potentials on SO(3), eqs. (16)-(25).
// Vector form: chi = [[W]], <chi, chi> = 2 |W|^2, d(R, R_j) = ||Log(R^T R_j)||_F = sqrt(2) |Log|.
#pragma once

#include <cmath>
#include <vector>

#include "varp/lie/so3.hpp"

namespace varp {

/// One attitude R_j of the potential (17) with exponential sub-potentials (19):
/// V_j = C_r exp(-d/l_r) - C_a exp(-d/l_a). A target has C_r = 0, an obstacle C_r >> C_a.
struct VarpAttitude {
  Mat3 R = Mat3::Identity();
  double Ca = 0.0, la = 1.0;  // attraction magnitude (rad^2/s^2 scale) and length (rad)
  double Cr = 0.0, lr = 1.0;  // repulsion magnitude and length
};

struct So3VarpParams {
  std::vector<VarpAttitude> attitudes;
  double alpha = 0.0;  // self-propulsion magnitude (rad/s^2), eq. (16)
  double mu = 0.5;     // friction (1/s), eq. (16)
};

/// Potential V(R) of eqs. (17), (19).
inline double so3_varp_potential(const So3VarpParams& P, const Mat3& R) {
  double V = 0.0;
  for (const auto& a : P.attitudes) {
    const double d = so3::dist(R, a.R);
    V += a.Cr * std::exp(-d / a.lr) - a.Ca * std::exp(-d / a.la);
  }
  return V;
}

/// Left-translated gradient L_R(grad_R V) as a vector, eq. (25):
///   sum_j (C_r/l_r e^{-d/l_r}/d - C_a/l_a e^{-d/l_a}/d) Log(R^T R_j).
/// At d = 0 the cone exp(-d/l) has no gradient; its term is taken as 0 (the 0/0 of eq. (25)).
inline Vec3 so3_varp_gradient(const So3VarpParams& P, const Mat3& R) {
  Vec3 g = Vec3::Zero();
  for (const auto& a : P.attitudes) {
    const Vec3 L = so3::Log(R.transpose() * a.R);
    const double d = std::sqrt(2.0) * L.norm();  // eq. (3)
    if (d == 0.0) continue;
    g += (a.Cr / a.lr * std::exp(-d / a.lr) - a.Ca / a.la * std::exp(-d / a.la)) / d * L;
  }
  return g;
}

/// Angular acceleration of the SO(3)-VARP, eq. (16):
///   chidot = alpha chi_hat - mu chi - L_R(grad_R V), chi_hat = chi/||chi||_F (0 at chi = 0).
inline Vec3 so3_varp_Wdot(const So3VarpParams& P, const Mat3& R, const Vec3& W) {
  const double nF = std::sqrt(2.0) * W.norm();  // ||chi||_F
  const Vec3 chi_hat = nF > 0.0 ? Vec3(W / nF) : Vec3::Zero();
  return P.alpha * chi_hat - P.mu * W - so3_varp_gradient(P, R);
}

/// Lyapunov energy E = 1/2 <chi, chi> + V(R) = |W|^2 + V(R); with alpha = 0 the exact flow has
/// Edot = -mu <chi, chi> = -2 mu |W|^2 <= 0.
inline double so3_varp_energy(const So3VarpParams& P, const Mat3& R, const Vec3& W) {
  return W.squaredNorm() + so3_varp_potential(P, R);
}

}  // namespace varp
