// Properties of lib/include/varp/so3.hpp: the maps between SO(3) and so(3), their accuracy near
// the two delicate places (angle 0 and angle pi), the metric objects of eq. (3), and the right
// Jacobian and its inverse that the Lie-group integrators rely on.
//
// Tolerances are stated in units of the double rounding unit u = 2^-53 = 1.1e-16 where it matters:
// a 3x3 rotation computed from a formula carries O(u) errors per entry, so "exact up to round-off"
// means a few u (we allow a factor ~10-50 above the worst case measured over the seeded samples,
// never more than what a genuinely wrong formula would produce: the smallest real bug, e.g. a
// series branch one term short, shows up as >= 1e-13).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "varp/model/random.hpp"
#include "varp/lie/so3.hpp"
#include "unit_roundoff.hpp"

namespace {

using varp::Mat3;
using varp::Vec3;
using varp::so3::kPi;
namespace so3 = varp::so3;


/// w = angle * (random unit axis).
Vec3 random_rotvec(varp::Rng& rng, double angle) { return angle * rng.unit_vector(); }

/// Random rotation vector with angle uniform in [0, max_angle).
Vec3 random_rotvec(varp::Rng& rng) { return random_rotvec(rng, rng.uniform(0.0, kPi)); }

Mat3 random_rotation(varp::Rng& rng) { return so3::Exp(random_rotvec(rng)); }

Mat3 random_matrix(varp::Rng& rng) {
  Mat3 M;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) M(i, j) = rng.uniform(-1.0, 1.0);
  return M;
}

/// Reference Exp evaluated in long double (64-bit mantissa) and rounded to double once: the only
/// error left in its result is the final rounding (<= u per entry), so it isolates Log's own error.
Mat3 exp_long_double(const Vec3& w) {
  using ld = long double;
  const ld x = w.x(), y = w.y(), z = w.z();
  const ld t2 = x * x + y * y + z * z;
  const ld t = std::sqrt(t2);
  const ld a = t2 == 0 ? 1.0L : std::sin(t) / t;
  const ld s = std::sin(t / 2);
  const ld b = t2 == 0 ? 0.5L : 2 * s * s / t2;
  const ld W[3][3] = {{0, -z, y}, {z, 0, -x}, {-y, x, 0}};
  Mat3 R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      ld ww = 0;
      for (int k = 0; k < 3; ++k) ww += W[i][k] * W[k][j];
      R(i, j) = static_cast<double>((i == j ? 1.0L : 0.0L) + a * W[i][j] + b * ww);
    }
  return R;
}

/// Reference C(t) = sum_{n>=1} |B_2n| t^(2n-2) / (2n)! (series of (1 - (t/2)cot(t/2))/t^2) in long
/// double with 10 terms for t^2 < 0.5 (truncation < 1e-22), the closed form in long double above
/// (cancellation error < 1e-19 / t^2 < 2e-19 there).
double dexp_inv_coeff_reference(double t2d) {
  using ld = long double;
  const ld t2 = t2d;
  if (t2 < 0.5L) {
    const ld B[] = {1.0L / 6,         1.0L / 30,   1.0L / 42,          1.0L / 30,
                    5.0L / 66,        691.0L / 2730, 7.0L / 6,         3617.0L / 510,
                    43867.0L / 798,   174611.0L / 330};
    ld sum = 0, p = 1, fact = 2;  // fact = (2n)!
    for (int n = 1; n <= 10; ++n) {
      if (n > 1) fact *= static_cast<ld>((2 * n - 1) * (2 * n));
      sum += B[n - 1] * p / fact;
      p *= t2;
    }
    return static_cast<double>(sum);
  }
  const ld h = std::sqrt(t2) / 2;
  return static_cast<double>((1 - h * std::cos(h) / std::sin(h)) / t2);
}

double fro(const Mat3& M) { return M.norm(); }

// ----------------------------------------------------------------------------------------------
// Exp / Log round trips.

// At w = 0 both maps are exact: Exp's series branch gives I + 1*0 + 1/2*0 and Log(I) has s = 0.
TEST(ExpLog, ExactAtIdentity) {
  EXPECT_EQ(so3::Exp(Vec3::Zero()), Mat3::Identity());
  EXPECT_EQ(so3::Log(Mat3::Identity()), Vec3::Zero());
  EXPECT_EQ(so3::angle(Mat3::Identity()), 0.0);
}

// |w| = 1e-8 (inside Exp's series branch and Log's theta < 1e-4 branch). Relative accuracy of
// Log(Exp(w)) is the point here: the skew part of R carries w to relative O(u) (the O(1) diagonal
// never enters vee), so a correct small-angle path keeps ~u relative error, whereas computing the
// angle by acos of the trace would lose all digits at this size. Tolerance 8u relative (measured:
// exact on these samples).
TEST(ExpLog, RoundTripRelativeAtTinyAngle) {
  varp::Rng rng(11);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 w = random_rotvec(rng, 1e-8);
    const Mat3 R = so3::Exp(w);
    EXPECT_LE((so3::Log(R) - w).norm(), 8 * kUnitRoundoff * w.norm()) << "w = " << w.transpose();
    EXPECT_LE(fro(so3::Exp(so3::Log(R)) - R), 4 * kUnitRoundoff);
    EXPECT_NEAR(so3::angle(R), 1e-8, 8 * kUnitRoundoff * 1e-8);
  }
}

// Random rotation vectors with angle uniform in [0, pi). Log is well conditioned away from pi
// (|d Log| <= (theta/2)/sin(theta/2) <= pi/2), so both round trips hold to a few u times the
// magnitudes involved; tolerance 1e-14 (measured <= 1.7e-15).
TEST(ExpLog, RoundTripAtRandomPoints) {
  varp::Rng rng(12);
  for (int k = 0; k < 20000; ++k) {
    const Vec3 w = random_rotvec(rng);
    const Mat3 R = so3::Exp(w);
    EXPECT_LE((so3::Log(R) - w).norm(), 1e-14) << "w = " << w.transpose();
    EXPECT_LE(fro(so3::Exp(so3::Log(R)) - R), 1e-14);
  }
}

// Within 1e-6 of pi, below it (angle pi - delta, delta log-uniform in [1e-16, 1e-6]): the skew part
// sin(theta) n is tiny, so the axis must come from the symmetric part. Tolerance 1e-14 as above.
TEST(ExpLog, RoundTripWithin1e6OfPi) {
  varp::Rng rng(13);
  for (int k = 0; k < 20000; ++k) {
    const double delta = std::pow(10.0, rng.uniform(-16.0, -6.0));
    const Vec3 w = random_rotvec(rng, kPi - delta);
    const Mat3 R = so3::Exp(w);
    const Vec3 L = so3::Log(R);
    // Below pi - 1e-15 the rounded R may be a rotation by exactly pi (or the axis may flip sign by
    // rounding), where -w is the same rotation; the group-level round trip must hold regardless.
    const double err = std::min((L - w).norm(), (L + w).norm());
    EXPECT_LE(err, 1e-14) << "delta = " << delta;
    if (delta > 1e-13) {
      EXPECT_LE((L - w).norm(), 1e-14) << "delta = " << delta;
    }
    EXPECT_LE(fro(so3::Exp(L) - R), 1e-14);
    EXPECT_LE(L.norm(), kPi * (1.0 + 4 * kUnitRoundoff));  // principal: |Log| <= pi up to round-off
  }
}

// Exactly at pi: Log(R) may be +w or -w (the same rotation). Check Exp(Log R) = R and |Log R| = pi,
// for the coordinate axes (R = diag(+-1), exactly representable up to Exp's O(u) off-diagonals)
// and random axes. Tolerance 1e-14 (a few u, as above).
TEST(ExpLog, AtExactlyPiReturnsAngleOfPi) {
  std::vector<Vec3> ws = {kPi * Vec3::UnitX(), kPi * Vec3::UnitY(), kPi * Vec3::UnitZ(),
                          -kPi * Vec3::UnitZ(), kPi * Vec3(1, 1, 0).normalized(),
                          kPi * Vec3(1, 1, 1).normalized()};
  varp::Rng rng(14);
  for (int k = 0; k < 1000; ++k) ws.push_back(random_rotvec(rng, kPi));
  for (const Vec3& w : ws) {
    const Mat3 R = so3::Exp(w);
    const Vec3 L = so3::Log(R);
    EXPECT_NEAR(L.norm(), kPi, 1e-14) << "w = " << w.transpose();
    EXPECT_LE(std::min((L - w).norm(), (L + w).norm()), 1e-14) << "w = " << w.transpose();
    EXPECT_LE(fro(so3::Exp(L) - R), 1e-14) << "w = " << w.transpose();
  }
  // The rotation by pi about x is diag(1, -1, -1); Log of the exact matrix has angle pi exactly
  // up to atan2's correctly rounded result.
  const Mat3 Rx = Vec3(1.0, -1.0, -1.0).asDiagonal();
  EXPECT_NEAR(so3::Log(Rx).norm(), kPi, 2 * kUnitRoundoff * kPi);
  EXPECT_LE((so3::Log(Rx).cwiseAbs() - kPi * Vec3::UnitX()).norm(), 2 * kUnitRoundoff * kPi);
}

// Accuracy of Log itself, against R = Exp(w) computed in long double and rounded once (so R is
// within u of the exact rotation entrywise). Log is Lipschitz with constant <= pi/2 in these norms
// for angles < pi, so the achievable error is a few u: we require 1e-14 (~ 90 u) at every angle,
// in particular at pi - 1e-6 and pi - 1e-10 (the brief asked for <= 1e-9 there; ~1e-15 is what a
// correct implementation achieves) and on both sides of every internal branch switch.
// Finding: before the fix in so3.hpp, angles up to pi - 1e-3 read the axis from the skew part
// sin(theta) n, of size 1e-3 there, losing three digits: error 2.1e-13 at pi - 1.001e-3 and
// 1.3e-13 at pi - 1.6e-3 (and the random round trip below failed at 2.2e-13). The symmetric-part
// branch now starts at kLogSymmetricAngle = 2.5 rad.
TEST(ExpLog, LogIsAccurateAtEveryAngle) {
  varp::Rng rng(15);
  std::vector<double> angles = {1e-12, 1e-8,  0.99e-4, 1.01e-4, 1e-3, 0.1,  0.5,  1.0,
                                2.0,   3.0,   3.04,    3.1,     3.14,
                                so3::kLogSymmetricAngle * (1 - 1e-9),
                                so3::kLogSymmetricAngle * (1 + 1e-9)};
  for (double delta : {0.11, 0.099, 0.03, 1.001e-3, 0.999e-3, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12})
    angles.push_back(kPi - delta);
  for (double theta : angles) {
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const Vec3 w = random_rotvec(rng, theta);
      worst = std::max(worst, (so3::Log(exp_long_double(w)) - w).norm());
    }
    EXPECT_LE(worst, 1e-14) << "theta = pi - " << kPi - theta;
  }
}

// Relative accuracy of Log near pi, as asked: |Log(R) - w| for |w| = pi - 1e-6 and pi - 1e-10, with
// R = Exp(w) from so3::Exp itself (so Exp's rounding is included). Requirement 1e-14 / pi = 3.2e-15
// relative (measured 3.5e-16, i.e. ~3u); the brief's 1e-9 is met with a wide margin.
TEST(ExpLog, LogNearPiRelativeAccuracy) {
  varp::Rng rng(16);
  for (double delta : {1e-6, 1e-10}) {
    double worst = 0.0;
    for (int k = 0; k < 5000; ++k) {
      const Vec3 w = random_rotvec(rng, kPi - delta);
      worst = std::max(worst, (so3::Log(so3::Exp(w)) - w).norm() / w.norm());
    }
    EXPECT_LE(worst, 1e-14 / kPi) << "delta = " << delta;
  }
}

// ----------------------------------------------------------------------------------------------
// Exp lands on SO(3).

// Orthogonality and det = 1 for random points and for large angles (|w| up to 1e4, many turns:
// the closed-form coefficients must stay consistent even when sin and cos are of large arguments).
// ||R^T R - I||_F: each entry is a 3-term dot product of entries carrying O(u) errors, so ~6u per
// entry and ~20u in Frobenius; tolerance 4e-15 (= 36u; measured <= 2.2e-15 for the defect and
// 1.6e-15 for the determinant). Any formula error (e.g. b = (1 - cos t)/t^2 with the wrong sign,
// or a series branch used out of range) gives >= 1e-9.
TEST(Exp, IsOrthogonalWithUnitDeterminant) {
  varp::Rng rng(21);
  for (double scale : {1e-3, 1.0, kPi, 10.0, 1e2, 1e3, 1e4}) {
    double worst_orth = 0.0, worst_det = 0.0;
    for (int k = 0; k < 5000; ++k) {
      const Mat3 R = so3::Exp(random_rotvec(rng, rng.uniform(0.0, scale)));
      worst_orth = std::max(worst_orth, so3::orthogonality_defect(R));
      worst_det = std::max(worst_det, std::abs(R.determinant() - 1.0));
    }
    EXPECT_LE(worst_orth, 4e-15) << "scale " << scale;
    EXPECT_LE(worst_det, 4e-15) << "scale " << scale;
  }
}

// orthogonality_defect is the Frobenius norm of R^T R - I: 0 on the identity, and for
// R = (1 + e) I it is sqrt(3) ((1+e)^2 - 1).
TEST(Exp, OrthogonalityDefectMeasuresDistanceFromOrthogonal) {
  EXPECT_EQ(so3::orthogonality_defect(Mat3::Identity()), 0.0);
  const double e = 1e-6;
  EXPECT_NEAR(so3::orthogonality_defect((1.0 + e) * Mat3::Identity()),
              std::sqrt(3.0) * ((1.0 + e) * (1.0 + e) - 1.0), 1e-15);
}

// ----------------------------------------------------------------------------------------------
// hat / vee / basis / inner.

// vee(hat(x)) = x and hat(vee(X)) = X for skew X are exact (only negations and an exact halving
// of 2x); hat(x) y = x cross y to a couple of ulps of |x||y| (different summation order).
TEST(HatVee, AreInverseAndHatIsTheCrossProduct) {
  varp::Rng rng(31);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 x(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    const Vec3 y(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    EXPECT_EQ(so3::vee(so3::hat(x)), x);
    const Mat3 X = so3::hat(y);
    EXPECT_EQ(so3::hat(so3::vee(X)), X);
    EXPECT_TRUE((so3::hat(x) + so3::hat(x).transpose()).isZero(0.0));
    EXPECT_LE((so3::hat(x) * y - x.cross(y)).norm(), 4 * kUnitRoundoff * x.norm() * y.norm());
  }
}

// On a general matrix vee returns vee of its skew part (the documented extension).
TEST(HatVee, VeeOfGeneralMatrixIsVeeOfSkewPart) {
  varp::Rng rng(32);
  for (int k = 0; k < 100; ++k) {
    const Mat3 M = random_matrix(rng);
    const Mat3 skew = 0.5 * (M - M.transpose());
    EXPECT_LE((so3::vee(M) - Vec3(skew(2, 1), skew(0, 2), skew(1, 0))).norm(), 4 * kUnitRoundoff);
  }
}

// basis(i) are the matrices chi_x, chi_y, chi_z written out in eq. (1) of the paper.
TEST(Basis, EqualsEquation1) {
  Mat3 chi_x, chi_y, chi_z;
  chi_x << 0, 0, 0, 0, 0, -1, 0, 1, 0;
  chi_y << 0, 0, 1, 0, 0, 0, -1, 0, 0;
  chi_z << 0, -1, 0, 1, 0, 0, 0, 0, 0;
  EXPECT_EQ(so3::basis(0), chi_x);
  EXPECT_EQ(so3::basis(1), chi_y);
  EXPECT_EQ(so3::basis(2), chi_z);
  // and they are orthogonal with <chi_i, chi_i> = 2 in the inner product of eq. (3)
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_EQ(so3::inner(so3::basis(i), so3::basis(j)), i == j ? 2.0 : 0.0);
}

// <U, V> = tr(U^T V) on random matrices (9-term sums of O(1) products: tolerance 16u), and on the
// algebra <hat(x), hat(y)> = 2 x.y.
TEST(Inner, EqualsTraceOfUTransposeV) {
  varp::Rng rng(33);
  for (int k = 0; k < 1000; ++k) {
    const Mat3 U = random_matrix(rng), V = random_matrix(rng);
    EXPECT_NEAR(so3::inner(U, V), (U.transpose() * V).trace(), 16 * kUnitRoundoff);
    const Vec3 x = U.col(0), y = V.col(1);
    EXPECT_NEAR(so3::inner(so3::hat(x), so3::hat(y)), 2.0 * x.dot(y), 16 * kUnitRoundoff);
  }
}

// ----------------------------------------------------------------------------------------------
// Riemannian distance of eq. (3).

// Symmetric, zero on the diagonal, equal to sqrt(2) * (rotation angle of X^T Y).
// dist(R, R) is not exactly 0 because R^T R = I + O(u): the angle of I + O(u) is O(u); tolerance 1e-15.
TEST(Dist, IsSymmetricZeroOnDiagonalAndSqrt2TimesAngle) {
  varp::Rng rng(41);
  EXPECT_EQ(so3::dist(Mat3::Identity(), Mat3::Identity()), 0.0);
  for (int k = 0; k < 2000; ++k) {
    const Mat3 X = random_rotation(rng);
    const Vec3 w = random_rotvec(rng);
    const Mat3 Y = X * so3::Exp(w);
    EXPECT_NEAR(so3::dist(X, Y), so3::dist(Y, X), 1e-15);
    EXPECT_LE(so3::dist(X, X), 1e-15);
    // ||Log(X^T Y)||_F = ||hat(w)||_F = sqrt(2)|w|: ~ a few u relative (tolerance 1e-14 absolute,
    // the Log tolerance above).
    EXPECT_NEAR(so3::dist(X, Y), std::sqrt(2.0) * w.norm(), 1e-14);
    EXPECT_NEAR(so3::dist(X, Y), so3::hat(so3::Log(X.transpose() * Y)).norm(), 1e-14);
  }
}

// Triangle inequality on random triples, and equality (to round-off) when Y lies on the minimal
// geodesic from X to Z, which a non-geodesic "distance" (e.g. the chordal ||X - Y||_F, or the
// squared angle) would violate. Tolerance 1e-14 (round-off of three distances).
TEST(Dist, SatisfiesTriangleInequalityWithEqualityOnGeodesics) {
  varp::Rng rng(42);
  for (int k = 0; k < 5000; ++k) {
    const Mat3 X = random_rotation(rng), Y = random_rotation(rng), Z = random_rotation(rng);
    EXPECT_LE(so3::dist(X, Z), so3::dist(X, Y) + so3::dist(Y, Z) + 1e-14);
    const Vec3 w = random_rotvec(rng);  // |w| < pi: Exp(s w), s in [0,1], is minimal
    const double s = rng.uniform(0.0, 1.0);
    const Mat3 G = X * so3::Exp(s * w), E = X * so3::Exp(w);
    EXPECT_NEAR(so3::dist(X, E), so3::dist(X, G) + so3::dist(G, E), 1e-14);
  }
}

// ----------------------------------------------------------------------------------------------
// Orthogonal projection onto T_R SO(3), eq. (3).

// Pi_R is the orthogonal projector onto T_R SO(3) = R so(3): it is idempotent, its image is
// tangent (R^T Pi_R(V) skew), it fixes tangent vectors R hat(x), and the residual V - Pi_R(V) is
// orthogonal to every tangent direction R chi_i. Tolerances: O(1) quantities from two or three
// chained 3x3 products, 4e-15 (= 36u; measured <= 2.4e-15).
TEST(ProjectTangent, IsTheOrthogonalProjectorOntoTangentSpace) {
  varp::Rng rng(51);
  for (int k = 0; k < 1000; ++k) {
    const Mat3 R = random_rotation(rng);
    const Mat3 V = random_matrix(rng);
    const Mat3 P = so3::project_tangent(R, V);
    EXPECT_LE(fro(so3::project_tangent(R, P) - P), 4e-15);
    const Mat3 S = R.transpose() * P;
    EXPECT_LE(fro(S + S.transpose()), 4e-15);
    // the projector returns R * skew(R^T V)
    const Mat3 RtV = R.transpose() * V;
    EXPECT_LE(fro(P - R * (0.5 * (RtV - RtV.transpose()))), 4e-15);
    const Vec3 x = V.col(0);
    EXPECT_LE(fro(so3::project_tangent(R, R * so3::hat(x)) - R * so3::hat(x)), 4e-15);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(so3::inner(V - P, R * so3::basis(i)), 0.0, 4e-15);
  }
}

// ----------------------------------------------------------------------------------------------
// Right Jacobian and its inverse.

// J_r^-1(w) J_r(w) = I for random w (|w| < 3), tiny w (1e-8, series branches of both), angles near
// 2.5 rad, and on both sides of each series switch (t^2 = 1e-6 for J_r, and dexp_inv_coeff's).
// Entries are O(1) (|J_r^-1| grows like 1/(2 pi - |w|), ~ 1.5 at 3 rad): tolerance 1e-14.
TEST(RightJacobian, InverseTimesJacobianIsIdentity) {
  varp::Rng rng(61);
  std::vector<Vec3> ws;
  for (int k = 0; k < 2000; ++k) ws.push_back(random_rotvec(rng, rng.uniform(0.0, 3.0)));
  for (int k = 0; k < 200; ++k) ws.push_back(random_rotvec(rng, 1e-8));
  for (int k = 0; k < 200; ++k) ws.push_back(random_rotvec(rng, rng.uniform(2.49, 2.51)));
  for (double t2 : {1e-6, 1e-4, so3::kDexpInvSeriesT2})
    for (double f : {1.0 - 1e-9, 1.0 + 1e-9})
      for (int k = 0; k < 50; ++k) ws.push_back(random_rotvec(rng, std::sqrt(t2 * f)));
  for (const Vec3& w : ws)
    EXPECT_LE(fro(so3::right_jacobian_inv(w) * so3::right_jacobian(w) - Mat3::Identity()), 1e-14)
        << "w = " << w.transpose();
}

// J_r(w) e_i = d/ds Log(Exp(w)^T Exp(w + s e_i)) at s = 0 (definition: Exp(w + dw) ~ Exp(w)
// Exp(J_r(w) dw)), by central differences with step d = 1e-5: truncation O(d^2 |J'''|) ~ 1e-11,
// round-off u / d ~ 1e-11 (measured 4e-11); tolerance 1e-9. A sign error in the A [[w]] term or the left Jacobian
// instead of the right one gives errors O(|w|) ~ 0.1-1.
TEST(RightJacobian, MatchesCentralFiniteDifferences) {
  varp::Rng rng(62);
  const double d = 1e-5;
  for (int k = 0; k < 200; ++k) {
    const Vec3 w = random_rotvec(rng, rng.uniform(0.0, 3.0));
    const Mat3 Rt = so3::Exp(w).transpose();
    const Mat3 J = so3::right_jacobian(w);
    for (int i = 0; i < 3; ++i) {
      const Vec3 e = Vec3::Unit(i);
      const Vec3 fd =
          (so3::Log(Rt * so3::Exp(w + d * e)) - so3::Log(Rt * so3::Exp(w - d * e))) / (2 * d);
      EXPECT_LE((fd - J.col(i)).norm(), 1e-9) << "w = " << w.transpose() << " i = " << i;
    }
  }
}

// dexp_inv(w, v) is J_r^-1(w) v without the matrix: same value to round-off (O(1) values, 8u).
TEST(RightJacobian, DexpInvEqualsInverseJacobianTimesVector) {
  varp::Rng rng(63);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 w = random_rotvec(rng, rng.uniform(0.0, 3.0));
    const Vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    EXPECT_LE((so3::dexp_inv(w, v) - so3::right_jacobian_inv(w) * v).norm(), 16 * kUnitRoundoff);
  }
}

// dexp_inv_coeff C(t) = (1 - (t/2) cot(t/2)) / t^2 is accurate to 1e-13 relative over
// [0, (2 pi)^2) against a long-double reference, and continuous across its series switch: the two
// branches, evaluated one ulp apart at the switch, agree to 1e-13 relative (C changes by ~1e-20
// over one ulp of t^2, so any difference is branch error).
// Finding: with the original switch at t^2 = 1e-4 the closed form just above it loses digits to
// cancellation (1 - h cot h ~ t^2/12 computed from O(1) terms: relative error ~ 2u * 12 / t^2):
// the jump was 1.06e-11 and the closed form's error 1e-11 there, above the 1e-12 asked for. The
// switch is now at t^2 = kDexpInvSeriesT2 = 0.05 with the series through t^8 (so3.hpp): measured
// jump 3.7e-15, worst error over the sweep 5.3e-14 (the closed form just above the switch).
TEST(RightJacobian, DexpInvCoeffIsAccurateAndContinuousAcrossSeriesSwitch) {
  const double s = so3::kDexpInvSeriesT2;
  const double below = so3::dexp_inv_coeff(std::nextafter(s, 0.0));
  const double above = so3::dexp_inv_coeff(s);
  EXPECT_LE(std::abs(above - below) / above, 1e-13);
  // The point the brief named, t^2 = 1e-4 (the old switch), from both sides.
  for (double t2 : {std::nextafter(1e-4, 0.0), 1e-4}) {
    const double ref = dexp_inv_coeff_reference(t2);
    EXPECT_LE(std::abs(so3::dexp_inv_coeff(t2) - ref) / ref, 1e-13) << "t2 = " << t2;
  }
  EXPECT_EQ(so3::dexp_inv_coeff(0.0), 1.0 / 12.0);
  double worst = 0.0, worst_t2 = 0.0;
  for (double t2 = 1e-12; t2 < 4 * kPi * kPi * 0.95; t2 *= 1.01) {
    const double ref = dexp_inv_coeff_reference(t2);
    const double err = std::abs(so3::dexp_inv_coeff(t2) - ref) / ref;
    if (err > worst) worst = err, worst_t2 = t2;
  }
  EXPECT_LE(worst, 1e-13) << "at t2 = " << worst_t2;
}

// The defining property of the right-trivialised dexp^-1: if w(s) solves w' = J_r^-1(w) W0 with
// constant W0 and w(0) = w0, then Exp(w(s)) = Exp(w0) Exp(s W0) (constant body rate). (With
// w0 = 0 the ODE has the trivial solution w = s W0 for any map with J(w) w = w, so w0 != 0 is what
// tests it.) Integrated with classical RK4, 1000 steps on s in [0, 1]: global error O(h^4)
// (measured 4e-15); tolerance 1e-12. A wrong coefficient C (e.g. 1/6 instead of the exact C(t)) or the left
// Jacobian's inverse (sign of the 1/2 term) gives O(1e-2..1e-1).
TEST(RightJacobian, InverseGeneratesConstantBodyRateFlow) {
  varp::Rng rng(64);
  for (int k = 0; k < 20; ++k) {
    const Vec3 w0 = random_rotvec(rng, rng.uniform(0.2, 1.5));
    const Vec3 W0 = random_rotvec(rng, rng.uniform(0.2, 1.5));
    const int n = 1000;
    const double h = 1.0 / n;
    Vec3 w = w0;
    auto f = [&](const Vec3& x) { return so3::dexp_inv(x, W0); };
    for (int i = 0; i < n; ++i) {
      const Vec3 k1 = f(w), k2 = f(w + 0.5 * h * k1), k3 = f(w + 0.5 * h * k2), k4 = f(w + h * k3);
      w += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    ASSERT_LT(w.norm(), 2.0 * kPi);
    EXPECT_LE(fro(so3::Exp(w) - so3::Exp(w0) * so3::Exp(W0)), 1e-12)
        << "w0 = " << w0.transpose() << " W0 = " << W0.transpose();
  }
}

}  // namespace
