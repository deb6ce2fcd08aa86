// Baseline for BM_Step: one Lie-Euler step (eqs. 59-60) of the double-VARP closed loop (eq. 68,
// tau2 in the world frame as printed in eq. 67, fixed target, no impulses), written by hand in
// plain scalar C++: double arrays, no Eigen, no abstraction, its own Rodrigues formula and a simple
// Log (valid for rotation angles below pi - 0.1, which the closed loop never approaches).
// It computes the same mathematics as LieEuler::do_step on DoubleVarpLoop (a test checks they
// agree to 1e-12 over 1000 steps), so BM_Step/lie-euler over BM_Step/handwritten is the cost of the
// library's abstractions and of its general-purpose SO(3) functions.
#pragma once

#include <cmath>

namespace varp::handwritten {

/// Everything the step needs, flattened.
struct Params {
  double C1, l1, C2, l2, Ceta, mu;  // gains, eqs. (61)-(67)
  double g, mass;                   // (m/s^2), (kg)
  double drag[3];                   // Gamma diagonal (kg/s)
  double target[3];                 // q_t (m), world frame
};

/// R row-major (R[3 i + j] = R_ij, body to world), W body rate, q and v world frame.
struct State {
  double R[9];
  double W[3], q[3], v[3];
};

/// One Lie-Euler step of size h: the vector field at (R, W, q, v), then
/// R <- R Exp(h W), (W, q, v) <- (W, q, v) + h (Wdot, v, vdot).
inline void step(const Params& p, State& s, double h) {
  const double* R = s.R;
  // eps = q_t - q (eq. 62), eta = exp(C_eta eps_z) (eq. 63)
  const double ex = p.target[0] - s.q[0], ey = p.target[1] - s.q[1], ez = p.target[2] - s.q[2];
  const double eta = std::exp(p.Ceta * ez);

  // Log(R): angle by atan2 (accurate at small angles), axis from the skew part.
  const double sx = 0.5 * (R[7] - R[5]), sy = 0.5 * (R[2] - R[6]), sz = 0.5 * (R[3] - R[1]);
  const double sn = std::sqrt(sx * sx + sy * sy + sz * sz);
  const double c = 0.5 * (R[0] + R[4] + R[8] - 1.0);
  const double theta = std::atan2(sn, c);
  double k;
  if (theta < 1e-4) {
    const double t2 = theta * theta;
    k = 1.0 + t2 / 6.0 + 7.0 * t2 * t2 / 360.0;
  } else {
    k = theta / sn;
  }
  const double Lx = k * sx, Ly = k * sy, Lz = k * sz;

  // tau1 = -C1 exp(-2 |L|^2 / l1) L (eq. 65)
  const double k1 = -p.C1 * std::exp(-2.0 * (Lx * Lx + Ly * Ly + Lz * Lz) / p.l1);
  // tau2 = C2 exp(-|eps|^2 / l2) (R e_z) x eps (eq. 67), R e_z = third column
  const double zx = R[2], zy = R[5], zz = R[8];
  const double k2 = p.C2 * std::exp(-(ex * ex + ey * ey + ez * ez) / p.l2);
  const double t2x = k2 * (zy * ez - zz * ey), t2y = k2 * (zz * ex - zx * ez),
               t2z = k2 * (zx * ey - zy * ex);
  // Wdot = -mu W + tau1 + tau2 (eq. 61)
  const double Wdx = -p.mu * s.W[0] + k1 * Lx + t2x;
  const double Wdy = -p.mu * s.W[1] + k1 * Ly + t2y;
  const double Wdz = -p.mu * s.W[2] + k1 * Lz + t2z;
  // vdot = g (eta R e_z / R33 - e_z) - Gamma v / M (eq. 68)
  const double f = p.g * eta / zz;
  const double vdx = f * zx - p.drag[0] * s.v[0] / p.mass;
  const double vdy = f * zy - p.drag[1] * s.v[1] / p.mass;
  const double vdz = f * zz - p.g - p.drag[2] * s.v[2] / p.mass;

  // Exp(phi), phi = h W: Rodrigues I + a [[phi]] + b [[phi]]^2, [[phi]]^2 = phi phi^T - t2 I,
  // a = sin t / t, b = (1 - cos t) / t^2 from one half-angle sine/cosine pair.
  const double px = h * s.W[0], py = h * s.W[1], pz = h * s.W[2];
  const double t2 = px * px + py * py + pz * pz;
  double a, b;
  if (t2 < 1e-8) {
    a = 1.0 - t2 / 6.0;
    b = 0.5 - t2 / 24.0;
  } else {
    const double t = std::sqrt(t2);
    const double sh = std::sin(0.5 * t), ch = std::cos(0.5 * t);
    a = 2.0 * sh * ch / t;
    b = 2.0 * sh * sh / t2;
  }
  const double d = 1.0 - b * t2;
  const double E[9] = {d + b * px * px, b * px * py - a * pz, b * px * pz + a * py,
                       b * py * px + a * pz, d + b * py * py, b * py * pz - a * px,
                       b * pz * px - a * py, b * pz * py + a * px, d + b * pz * pz};
  // R <- R E
  double Rn[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      Rn[3 * i + j] = R[3 * i] * E[j] + R[3 * i + 1] * E[3 + j] + R[3 * i + 2] * E[6 + j];
  for (int i = 0; i < 9; ++i) s.R[i] = Rn[i];

  // Euclidean part, explicit Euler with the derivative at the start of the step (eq. 60)
  s.W[0] += h * Wdx;
  s.W[1] += h * Wdy;
  s.W[2] += h * Wdz;
  for (int i = 0; i < 3; ++i) s.q[i] += h * s.v[i];
  s.v[0] += h * vdx;
  s.v[1] += h * vdy;
  s.v[2] += h * vdz;
}

}  // namespace varp::handwritten
