// SO(3): the rotation group, its algebra so(3) and the maps between them.
//
// Minimum API in the manner of manif/Sophus: hat/vee, Exp, Log, compose (matrix product), act
// (matrix-vector product); everything else (distance, Jacobians) is derived from these once.
// Conventions (see docs/model.md):
//  - R_WB maps body coordinates to world coordinates; Rdot = R [[W_B]] (body angular velocity).
//  - Exp is the standard Rodrigues formula Exp(phi n) = I + sin(phi)[[n]] + (1-cos(phi))[[n]]^2.
//    The paper's eq. (4) carries "- sin(phi)[[n]]" and is the rotation by -phi (docs/model.md).
//  - Log is the principal logarithm: |Log(R)| = theta in [0, pi].
//  - Vectors w in R^3 stand for algebra elements [[w]]; the paper's Frobenius norms of algebra
//    elements are ||[[w]]||_F = sqrt(2) |w|.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "varp/lie/types.hpp"

namespace varp {

namespace so3 {

/// [[x]]: R^3 -> so(3), eq. (2).
inline Mat3 hat(const Vec3& x) {
  Mat3 X;
  X << 0.0, -x.z(), x.y(),  //
      x.z(), 0.0, -x.x(),   //
      -x.y(), x.x(), 0.0;
  return X;
}

/// Inverse of hat on so(3); on a general matrix it returns vee of its skew part.
inline Vec3 vee(const Mat3& X) {
  return 0.5 * Vec3(X(2, 1) - X(1, 2), X(0, 2) - X(2, 0), X(1, 0) - X(0, 1));
}

/// Basis of so(3), eq. (1): chi_x, chi_y, chi_z = hat(e_x), hat(e_y), hat(e_z).
inline Mat3 basis(int i) { return hat(Vec3::Unit(i)); }

/// <U, V> = tr(U^T V), the inner product of eq. (3).
inline double inner(const Mat3& U, const Mat3& V) { return (U.array() * V.array()).sum(); }

/// Exp: so(3) -> SO(3), Rodrigues' formula with the standard sign (not eq. (4), see header).
/// Series branch below theta^2 = 1e-8 where 1-cos and sin/theta lose digits (errors O(theta^4)).
/// a = sin(t)/t and b = (1 - cos t)/t^2 come from one sine/cosine pair of t/2 (a single sincos
/// call), and [[w]]^2 = w w^T - t^2 I is written out entrywise (no 3x3 product).
inline Mat3 Exp(const Vec3& w) {
  const double t2 = w.squaredNorm();
  double a, b;  // R = I + a [[w]] + b [[w]]^2
  if (t2 < 1e-8) {
    a = 1.0 - t2 / 6.0;
    b = 0.5 - t2 / 24.0;
  } else {
    const double t = std::sqrt(t2);
    const double s = std::sin(0.5 * t), c = std::cos(0.5 * t);
    a = 2.0 * s * c / t;   // sin t / t
    b = 2.0 * s * s / t2;  // (1 - cos t)/t^2 without cancellation
  }
  const double x = w.x(), y = w.y(), z = w.z();
  const double d = 1.0 - b * t2;
  const double bxy = b * x * y, bxz = b * x * z, byz = b * y * z;
  const double ax = a * x, ay = a * y, az = a * z;
  Mat3 R;
  R << d + b * x * x, bxy - az, bxz + ay,  //
      bxy + az, d + b * y * y, byz - ax,   //
      bxz - ay, byz + ax, d + b * z * z;
  return R;
}

/// Principal Log: SO(3) -> so(3) as a vector, |Log R| in [0, pi].
/// The angle comes from atan2(|vee(R - R^T)|/2, (tr R - 1)/2), accurate for every angle (no acos
/// of a trace near +-1). The skew part s = sin(theta) n gives the axis with an error of
/// ~u / sin(theta) (u = 2^-53), which grows near pi; above theta = kLogSymmetricAngle the axis is
/// read instead from the symmetric part R + R^T - (tr R - 1) I = 2 (1 - cos theta) n n^T (largest
/// diagonal column; error ~u / (1 - cos theta)), with its sign taken from the skew part; at
/// exactly pi both signs are the same rotation. Error of Log <= ~1e-15 at every angle (tests).
inline constexpr double kLogSymmetricAngle = 2.5;  // rad; skew branch error there ~ 5.5 u
inline Vec3 Log(const Mat3& R) {
  const Vec3 s = vee(R);  // = sin(theta) n
  const double sn = s.norm();
  const double c = 0.5 * (R.trace() - 1.0);  // cos(theta)
  const double theta = std::atan2(sn, c);
  if (theta < 1e-4) {
    // theta/sin(theta) = 1 + theta^2/6 + 7 theta^4/360 (error < 1e-17 here).
    const double t2 = theta * theta;
    return (1.0 + t2 / 6.0 + 7.0 * t2 * t2 / 360.0) * s;
  }
  if (theta < kLogSymmetricAngle) return (theta / sn) * s;
  // Near pi: column k of (R + R^T)/2 - c I = (1 - c) n n^T is (1 - c) n_k n, k the largest
  // diagonal entry (n_k^2 >= 1/3), so n = +-column / |column|.
  int k = 0;
  if (R(1, 1) > R(k, k)) k = 1;
  if (R(2, 2) > R(k, k)) k = 2;
  Vec3 col = 0.5 * (R.col(k) + R.row(k).transpose());
  col[k] = R(k, k) - c;
  const double sgn = col.dot(s) < 0.0 ? -1.0 : 1.0;
  return (sgn * theta / col.norm()) * col;
}

/// Rotation angle of R in [0, pi], accurate everywhere (same formula as Log).
inline double angle(const Mat3& R) { return std::atan2(vee(R).norm(), 0.5 * (R.trace() - 1.0)); }

/// Riemannian distance of eq. (3): d(X, Y) = ||Log(X^T Y)||_F = sqrt(2) * angle(X^T Y).
inline double dist(const Mat3& X, const Mat3& Y) {
  return std::sqrt(2.0) * angle(X.transpose() * Y);
}

/// Orthogonal projection onto T_R SO(3), eq. (3): Pi_R(V) = 1/2 R (R^T V - V^T R).
inline Mat3 project_tangent(const Mat3& R, const Mat3& V) {
  const Mat3 RtV = R.transpose() * V;
  return 0.5 * R * (RtV - RtV.transpose());
}

/// Coefficients of the right Jacobian J_r(w) = I - A [[w]] + B [[w]]^2, A = (1-cos t)/t^2,
/// B = (t - sin t)/t^3, with their series below t^2 = 1e-6.
inline Mat3 right_jacobian(const Vec3& w) {
  const double t2 = w.squaredNorm();
  double A, B;
  if (t2 < 1e-6) {
    A = 0.5 - t2 / 24.0;
    B = 1.0 / 6.0 - t2 / 120.0;
  } else {
    const double t = std::sqrt(t2);
    const double s = std::sin(0.5 * t);
    A = 2.0 * s * s / t2;
    B = (t - std::sin(t)) / (t2 * t);
  }
  const Mat3 W = hat(w);
  return Mat3::Identity() - A * W + B * (W * W);
}

/// Coefficient C(t) = (1 - (t/2) cot(t/2)) / t^2 of the closed-form inverse right Jacobian.
/// The closed form cancels (1 - h cot h ~ t^2/12 from O(1) terms: relative error ~ 25 u / t^2,
/// 1e-11 at t^2 = 1e-4), so below t^2 = kDexpInvSeriesT2 the series
/// C = sum_{n>=1} |B_2n| t^(2n-2) / (2n)! = 1/12 + t^2/720 + t^4/30240 + t^6/1209600
///     + t^8/47900160 + ...
/// is used (truncation 6.3e-9 t^10 relative). Both branches are within 6e-14 relative of the exact
/// value everywhere (5e-14 for the closed form at the switch, 2.5e-15 for the series).
inline constexpr double kDexpInvSeriesT2 = 0.05;
inline double dexp_inv_coeff(double t2) {
  if (t2 < kDexpInvSeriesT2)
    return 1.0 / 12.0 +
           t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 + t2 / 47900160.0)));
  const double t = std::sqrt(t2);
  const double h = 0.5 * t;
  return (1.0 - h * std::cos(h) / std::sin(h)) / t2;
}

/// Closed-form inverse of the right Jacobian (right-trivialised dexp^-1):
/// J_r^-1(w) = I + 1/2 [[w]] + C(|w|) [[w]]^2. If R(s) = R0 Exp(w(s)) and R^T Rdot = [[W]], then
/// wdot = J_r^-1(w) W. Valid for |w| < 2 pi (singular at 2 pi).
inline Mat3 right_jacobian_inv(const Vec3& w) {
  const Mat3 W = hat(w);
  return Mat3::Identity() + 0.5 * W + dexp_inv_coeff(w.squaredNorm()) * (W * W);
}

/// J_r^-1(w) v without forming the matrix: v + 1/2 w x v + C w x (w x v).
inline Vec3 dexp_inv(const Vec3& w, const Vec3& v) {
  const Vec3 wv = w.cross(v);
  return v + 0.5 * wv + dexp_inv_coeff(w.squaredNorm()) * w.cross(wv);
}

/// Orthogonality defect ||R^T R - I||_F (0 on SO(3)).
inline double orthogonality_defect(const Mat3& R) {
  return (R.transpose() * R - Mat3::Identity()).norm();
}

}  // namespace so3
}  // namespace varp
