// Properties of the model headers: vehicle.hpp, plant.hpp (eq. 26), allocation.hpp (eqs. 49, 52),
// double_varp.hpp (eqs. 61-69), closed_loop.hpp (eq. 68) and so3_varp.hpp (eqs. 16-25).
// Every expected value is derived independently of the code under test (a different formula, a
// matrix form instead of a vector form, a finite difference, or the paper's printed number).
//
// Tolerances: u = 2^-53 = 1.1e-16 is the unit round-off. "Same quantity by a different formula"
// comparisons allow ~10-100 u relative to the magnitude of the terms involved (each side is a
// handful of products and sums); finite-difference comparisons allow the truncation + round-off
// error of the stencil, estimated in each test.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "varp/model/allocation.hpp"
#include "varp/loops/double_varp_loop.hpp"
#include "varp/control/double_varp.hpp"
#include "varp/model/quadcopter.hpp"
#include "varp/model/random.hpp"
#include "varp/lie/so3.hpp"
#include "varp/control/so3_varp.hpp"
#include "varp/model/vehicle.hpp"
#include "unit_roundoff.hpp"

namespace {

using namespace varp;
using so3::kPi;

Vec3 uniform_vec(Rng& rng, double lo, double hi) {
  return Vec3(rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(lo, hi));
}
Vec4 uniform_vec4(Rng& rng, double lo, double hi) {
  return Vec4(rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(lo, hi));
}
Mat3 random_attitude(Rng& rng, double max_angle = kPi) {
  return so3::Exp(rng.uniform(0.0, max_angle) * rng.unit_vector());
}
Mat3 diag(const Vec3& d) { return d.asDiagonal(); }
Mat3 commutator(const Mat3& A, const Mat3& B) { return A * B - B * A; }

// ----------------------------------------------------------------------------------------------
// Inertia: D and Jhat (eq. 27, docs/model.md).

// D [[x]] D = Jhat [[x]] + [[x]] Jhat = [[J x]] for every x: the identity that makes eq. (26) the
// Euler equation. Entries are O(|J x|) ~ 1e-2 built from 2 products: tolerance 8u |J||x|.
TEST(Inertia, DSandwichEqualsJhatAnticommutatorEqualsHatJx) {
  const VehicleParams p;
  const Mat3 D = diag(inertia_D(p));
  const Mat3 Jh = inertia_hat(p);
  Rng rng(101);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 x = uniform_vec(rng, -10, 10);
    const Mat3 X = so3::hat(x);
    const Mat3 hJx = so3::hat(p.inertia().cwiseProduct(x));
    const double tol = 8 * kUnitRoundoff * p.Jz * x.norm();
    EXPECT_LE((D * X * D - hJx).norm(), tol);
    EXPECT_LE((Jh * X + X * Jh - hJx).norm(), tol);
  }
  // Jhat = 1/2 tr(J) I - J by its definition, written out for Table 1.
  const double half_tr = 0.5 * (7.5e-3 + 7.5e-3 + 1.3e-2);
  EXPECT_EQ(Jh, diag(Vec3(half_tr - 7.5e-3, half_tr - 7.5e-3, half_tr - 1.3e-2)));
}

// ----------------------------------------------------------------------------------------------
// Plant, eq. (26).

// plant_rates evaluates eq. (26)'s matrix form; it must equal the body-frame Euler equation with
// rotor gyroscopics, J Wdot = -W x JW + h x W - hdot + tau, at random states, rotor speeds and
// rotor accelerations. |Wdot| reaches ~1e3 rad/s^2; the two sides are different arrangements of
// ~10 O(|tau|) terms: tolerance 1e-13 relative to the largest term (|tau| / Jx).
TEST(Plant, RatesEqualBodyFrameEulerEquation) {
  const VehicleParams p;
  const Vec3 J = p.inertia();
  Rng rng(111);
  for (int k = 0; k < 2000; ++k) {
    const Mat3 R = random_attitude(rng);
    const Vec3 W = uniform_vec(rng, -6, 6);
    const Vec3 v = uniform_vec(rng, -3, 3);
    const Vec4 w = uniform_vec4(rng, p.w_min, p.w_max);
    const Vec4 wdot = uniform_vec4(rng, -2000, 2000);
    const Vec3 h = rotor_momentum(p, w), hdot = rotor_momentum(p, wdot);
    const Vec3 tau = rotor_torque(p, w);
    const Vec3 euler = (-W.cross(J.cwiseProduct(W)) + h.cross(W) - hdot + tau).cwiseQuotient(J);
    const PlantRates r = plant_rates(p, R, W, v, w, wdot);
    const double scale = (tau.norm() + W.squaredNorm() * J.maxCoeff() + h.norm() * W.norm() +
                          hdot.norm()) / J.minCoeff();
    EXPECT_LE((r.Wdot - euler).norm(), 1e-13 * scale) << "k = " << k;
  }
}

// Rotor torque and momentum are the expressions of eq. (26) component by component: roll and
// pitch b r (w4^2 - w2^2), b r (w3^2 - w1^2), yaw gamma (-w1^2 + w2^2 - w3^2 + w4^2),
// h = J_R (-w1 + w2 - w3 + w4) e_z, thrust 1/2 b sum w_i^2 (docs/model.md: the 1/2 only in the thrust).
// Checked on one rotor at a time (so a swapped index or sign shows): tolerance 4u relative.
TEST(Plant, RotorTermsFollowEquation26RotorByRotor) {
  VehicleParams p;
  p.rotor_spin = RotorSpin::paper;  // eq. (26) as written
  const double w0 = 300.0, w02 = w0 * w0;
  const Vec3 expected_torque[4] = {Vec3(0, -p.b * p.r * w02, -p.gamma * w02),
                                   Vec3(-p.b * p.r * w02, 0, p.gamma * w02),
                                   Vec3(0, p.b * p.r * w02, -p.gamma * w02),
                                   Vec3(p.b * p.r * w02, 0, p.gamma * w02)};
  const double sign_h[4] = {-1, 1, -1, 1};
  for (int i = 0; i < 4; ++i) {
    Vec4 w = Vec4::Zero();
    w[i] = w0;
    EXPECT_LE((rotor_torque(p, w) - expected_torque[i]).norm(), 4 * kUnitRoundoff * expected_torque[i].norm());
    EXPECT_EQ(rotor_momentum(p, w), Vec3(0, 0, sign_h[i] * p.JR * w0));
    EXPECT_NEAR(rotor_thrust(p, w), 0.5 * p.b * w02, 4 * kUnitRoundoff * p.b * w02);
  }
  // The physical pairing (the default) flips the momentum and nothing else.
  p.rotor_spin = RotorSpin::physical;
  for (int i = 0; i < 4; ++i) {
    Vec4 w = Vec4::Zero();
    w[i] = w0;
    EXPECT_EQ(rotor_momentum(p, w), Vec3(0, 0, -sign_h[i] * p.JR * w0));
    EXPECT_LE((rotor_torque(p, w) - expected_torque[i]).norm(), 4 * kUnitRoundoff * expected_torque[i].norm());
  }
}

// Hover speed: w_ss = sqrt(M g / 2b) = 319.2 rad/s, 3048 rpm (the value the paper prints in the
// caption of Figure 2, from [32]); within 0.5 rpm (the paper rounds to integer rpm) and 0.05 rad/s
// of docs/model.md's 319.2. Independent physical check: four rotors at w_ss lift exactly the weight
// (thrust = 1/2 b 4 w_ss^2 = M g), to 8u relative.
TEST(Vehicle, HoverSpeedIs3048RpmAndBalancesWeight) {
  const VehicleParams p;
  EXPECT_NEAR(rad_to_rpm(p.hover_speed()), 3048.0, 0.5);
  EXPECT_NEAR(p.hover_speed(), 319.2, 0.05);
  const Vec4 w = Vec4::Constant(p.hover_speed());
  EXPECT_NEAR(rotor_thrust(p, w), p.mass * p.g, 8 * kUnitRoundoff * p.mass * p.g);
  EXPECT_NEAR(rad_to_rpm(kPi), 30.0, 4 * kUnitRoundoff * 30.0);  // eq. (70): pi rad/s = 30 rpm
}

// Hover is an equilibrium of eq. (26): R = I, W = 0, v = 0 and all rotors at w_ss give Wdot = 0
// (exactly: equal rotor speeds cancel term by term) and vdot = thrust/M - g = 0 up to the rounding
// of w_ss^2 (tolerance 8u g).
TEST(Plant, HoverIsAnEquilibrium) {
  const VehicleParams p;
  const Vec4 w = Vec4::Constant(p.hover_speed());
  const PlantRates r =
      plant_rates(p, Mat3::Identity(), Vec3::Zero(), Vec3::Zero(), w, Vec4::Zero());
  EXPECT_EQ(r.Wdot, Vec3::Zero());
  EXPECT_LE(r.vdot.norm(), 8 * kUnitRoundoff * p.g);
}

// ----------------------------------------------------------------------------------------------
// Lemma 1: the covariant derivative of Rdot along itself is R chidot, i.e. the tangent projection
// of the naive second derivative Rddot is R chidot (the normal part is R chi^2).
//
// Curve R(t) = A(t) B(t), A = Exp(t a), B = Exp(t^2 b). Then Rdot = A [[a]] B + A B [[2 t b]], so
// chi = R^T Rdot = [[B^T a + 2 t b]] and, with d/dt B^T = -[[2 t b]] B^T,
// chidot = [[-2 t b x (B^T a) + 2 b]]. Rddot is taken by a central second difference with
// Richardson extrapolation: (4 D(h/2) - D(h)) / 3, h = 2e-3, truncation O(h^4) ~ 1e-11, round-off
// ~ 16 u / h^2 ~ 5e-10; tolerance 1e-8. The normal component |R chi^2| is O(1), so a projection that
// kept it (or the wrong sign in eq. (3)'s projector) fails by ~1.
TEST(Lemma1, TangentProjectionOfRddotIsRChidot) {
  Rng rng(121);
  for (int k = 0; k < 200; ++k) {
    const Vec3 a = uniform_vec(rng, -1.5, 1.5), b = uniform_vec(rng, -1.0, 1.0);
    const double t = rng.uniform(-1.0, 1.0);
    auto Rt = [&](double s) { return Mat3(so3::Exp(s * a) * so3::Exp(s * s * b)); };
    const Mat3 R = Rt(t);
    const Mat3 B = so3::Exp(t * t * b);
    const Vec3 chi = B.transpose() * a + 2 * t * b;
    const Vec3 chidot = -2 * t * b.cross(B.transpose() * a) + 2 * b;
    // chi itself against a central first difference (checks the derivation above): O(h^2) ~ 1e-7.
    const double h1 = 1e-5;
    const Mat3 Rdot_fd = (Rt(t + h1) - Rt(t - h1)) / (2 * h1);
    EXPECT_LE((R.transpose() * Rdot_fd - so3::hat(chi)).norm(), 1e-8);
    auto second = [&](double h) { return Mat3((Rt(t + h) - 2.0 * R + Rt(t - h)) / (h * h)); };
    const double h = 2e-3;
    const Mat3 Rddot = (4.0 * second(h / 2) - second(h)) / 3.0;
    EXPECT_LE((so3::project_tangent(R, Rddot) - R * so3::hat(chidot)).norm(), 1e-8) << "k " << k;
    // and the naive derivative is R (chi^2 + chidot), whose normal part is not small here
    const Mat3 chiM = so3::hat(chi);
    EXPECT_LE((Rddot - R * (chiM * chiM + so3::hat(chidot))).norm(), 1e-8);
  }
}

// ----------------------------------------------------------------------------------------------
// Allocation, eq. (49) with eq. (52).

// For random torques, throttles and tilts, the allocated rotor speeds reproduce the torque through
// eq. (26)'s rotor_torque, and the collective thrust times R33 is eta M g (eq. 52: the vertical
// thrust component is the throttle times the weight). Round-off: w^2 ~ 1e5 carries ~2u after sqrt
// and squaring, torques are differences times b r ~ 7e-6: ~1e-15 N m; tolerance 1e-14 N m and 8u
// relative for the thrust.
TEST(Allocation, RoundTripReproducesTorqueAndThrottleThrust) {
  const VehicleParams p;
  Rng rng(131);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 tau(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.02, 0.02));
    const double eta = rng.uniform(0.7, 1.4);
    const double tilt = rng.uniform(0.0, 0.5);
    const double R33 = std::cos(tilt);
    const Vec4 w2 = allocate_squared(p, tau, eta, R33);
    ASSERT_TRUE((w2.array() > 0.0).all());
    const Vec4 w = rotor_speeds(w2);
    EXPECT_LE((rotor_torque(p, w) - tau).norm(), 1e-14) << "k " << k;
    EXPECT_NEAR(rotor_thrust(p, w) * R33, eta * p.mass * p.g, 8 * kUnitRoundoff * eta * p.mass * p.g);
  }
  // With eta = 1 and no torque this is hover: every rotor at w_ss / sqrt(R33).
  const Vec4 w = rotor_speeds(allocate_squared(p, Vec3::Zero(), 1.0, 1.0));
  EXPECT_LE((w - Vec4::Constant(p.hover_speed())).norm(), 8 * kUnitRoundoff * p.hover_speed());
}

// A negative squared speed cannot be realised: rotor_speeds marks it NaN (and only it).
TEST(Allocation, NegativeSquaredSpeedIsMarkedNaN) {
  const Vec4 w = rotor_speeds(Vec4(4.0, -1.0, 9.0, 0.0));
  EXPECT_EQ(w[0], 2.0);
  EXPECT_TRUE(std::isnan(w[1]));
  EXPECT_EQ(w[2], 3.0);
  EXPECT_EQ(w[3], 0.0);
}

// ----------------------------------------------------------------------------------------------
// Double-VARP control, eqs. (61)-(69).

// The closed loop (eq. 68) at its target, level (R = I) and at rest has zero derivative: eps = 0
// gives eta = 1 and tau2 = 0, Log(I) = 0 gives tau1 = 0, and eta R e_z / R33 - e_z = 0. All of it
// is exact in floating point, in both frames of tau2.
TEST(ClosedLoop, TargetAtRestIsAnEquilibrium) {
  for (Tau2Frame frame : {Tau2Frame::world, Tau2Frame::body}) {
    DoubleVarpLoop sys;
    sys.tau2_frame = frame;
    sys.targets.points = {Vec3(4.0, -1.0, 2.5)};
    State s;
    q(s) = sys.targets.points[0];
    StateDot d;
    d.xi = Vec3::Constant(1.0);  // so that "unchanged" cannot pass for "zero"
    d.x.setConstant(1.0);
    sys(s, 0.0, d);
    EXPECT_EQ(d.xi, Vec3::Zero());
    EXPECT_EQ(d.x, (VecN<9>::Zero()));
  }
}

// tau_VARP in vector form equals the literal matrix form of eq. (69),
//   -mu D chi D + D tau1 D + D tau2 D - [Jhat, chi^2] - [beta, chi] + betadot,
// built as 3x3 matrices (with the commanded chidot = -mu chi + tau1 + tau2 of eq. 61).
// Terms are O(J |W|^2 + J |tau|) ~ 0.5; tolerance 1e-13 relative to the largest term.
TEST(TauVarp, VectorFormEqualsMatrixFormOfEq69) {
  const VehicleParams p;
  const Mat3 D = diag(inertia_D(p));
  const Mat3 Jh = inertia_hat(p);
  Rng rng(141);
  for (int k = 0; k < 2000; ++k) {
    const Vec3 W = uniform_vec(rng, -6, 6), t1 = uniform_vec(rng, -3, 3), t2 = uniform_vec(rng, -3, 3);
    const double mu = rng.uniform(0.0, 2.0);
    const Vec3 h = uniform_vec(rng, -0.05, 0.05), hdot = uniform_vec(rng, -0.5, 0.5);
    const Mat3 chi = so3::hat(W), beta = so3::hat(h), betadot = so3::hat(hdot);
    const Mat3 M = -mu * D * chi * D + D * so3::hat(t1) * D + D * so3::hat(t2) * D -
                   commutator(Jh, chi * chi) - commutator(beta, chi) + betadot;
    const Vec3 tv = tau_varp(p, -mu * W + t1 + t2, W, h, hdot);
    const double scale = p.Jz * (W.squaredNorm() + mu * W.norm() + t1.norm() + t2.norm()) +
                         h.norm() * W.norm() + hdot.norm();
    EXPECT_LE((so3::hat(tv) - M).norm(), 1e-13 * scale) << "k " << k;
    // eq. (69)'s matrix is skew: it is a torque in so(3)
    EXPECT_LE((M + M.transpose()).norm(), 1e-13 * scale);
  }
}

// Dynamics replacement (eqs. 37, 69): the torque tau_VARP(Wdot_cmd, W, h, hdot) makes the plant's
// angular acceleration equal the commanded one.
// (a) In the Euler equation J Wdot = -W x JW + h x W - hdot + tau with h, hdot from arbitrary rotor
//     speeds w and accelerations wdot.
// (b) Through the real chain: allocation (eqs. 49/52) -> rotor speeds -> plant_rates (eq. 26).
//     The rotor speeds enter tau_VARP through h (the algebraic loop of docs/model.md); it is closed here
//     by fixed-point iteration w <- sqrt(allocate(tau_VARP(h(w)))) (contraction factor
//     ~ J_R |W| / (2 b r w) ~ 1e-2), so plant_rates must reproduce Wdot_cmd and the translational
//     acceleration of the idealised closed loop (eq. 61/68) for the same throttle.
// Tolerance 1e-11 rad/s^2 and m/s^2 (Wdot ~ 1e2 built from O(|tau|/J) terms: ~1e-13 expected).
TEST(TauVarp, ReplacesPlantDynamicsWithCommandedAcceleration) {
  const VehicleParams p;
  const Vec3 J = p.inertia();
  Rng rng(142);
  for (int k = 0; k < 1000; ++k) {
    // commanded accelerations of the size the controller produces (|tau1|, |tau2| <= ~C1 = 2),
    // with margin, but small enough for every rotor to stay realizable (w^2 > 0)
    const Vec3 Wdot_cmd(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-1, 1));
    const Vec3 W = uniform_vec(rng, -3, 3);
    // rotor accelerations: the yaw authority 4 gamma w^2 ~ 0.3 N m bounds hdot_z = J_R sum(+-wdot)
    // for (b) to be realizable, so |wdot| <= 200 rad/s^2 (hdot_z <= 0.05 N m)
    const Vec4 wdot = uniform_vec4(rng, -200, 200);
    const Vec3 hdot = rotor_momentum(p, wdot);
    // (a)
    const Vec4 w_any = uniform_vec4(rng, p.w_min, p.w_max);
    const Vec3 h_any = rotor_momentum(p, w_any);
    const Vec3 tau_a = tau_varp(p, Wdot_cmd, W, h_any, hdot);
    const Vec3 Wdot_a =
        (-W.cross(J.cwiseProduct(W)) + h_any.cross(W) - hdot + tau_a).cwiseQuotient(J);
    EXPECT_LE((Wdot_a - Wdot_cmd).norm(), 1e-11);
    // (b)
    const Mat3 R = so3::Exp(rng.uniform(0.0, 0.6) * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.3, 0.3)).normalized());
    const Vec3 v = uniform_vec(rng, -2, 2);
    const double eta = rng.uniform(0.8, 1.25);
    Vec4 w = Vec4::Constant(p.hover_speed());
    for (int it = 0; it < 30; ++it)
      w = rotor_speeds(allocate_squared(p, tau_varp(p, Wdot_cmd, W, rotor_momentum(p, w), hdot),
                                        eta, R(2, 2)));
    ASSERT_TRUE(w.allFinite()) << "k " << k;
    const PlantRates r = plant_rates(p, R, W, v, w, wdot);
    EXPECT_LE((r.Wdot - Wdot_cmd).norm(), 1e-11) << "k " << k;
    EXPECT_LE((r.vdot - closed_loop_vdot(p, eta, R, v, Vec3::Zero())).norm(), 1e-11) << "k " << k;
  }
}

// Control effort, eq. (50): 1/2 sqrt(<u, u>) with u = D^-1 [[tau]] D^-1 built as a matrix and the
// trace inner product of eq. (3). Tolerance 1e-14 relative.
TEST(ControlEffort, EqualsHalfSqrtInnerOfSandwichedTorque) {
  const VehicleParams p;
  const Mat3 Dinv = diag(inertia_D(p).cwiseInverse());
  Rng rng(151);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 tau = uniform_vec(rng, -0.3, 0.3);
    const Mat3 U = Dinv * so3::hat(tau) * Dinv;
    const double expected = 0.5 * std::sqrt(so3::inner(U, U));
    EXPECT_NEAR(control_effort(p, tau), expected, 1e-14 * expected);
  }
}

// Inclination: equals acos(R33) where acos is accurate (tilt >= 0.1 rad: acos' error
// u / sin(theta) <= 1e-15), and stays accurate near 0 where acos(R33) is useless: for
// R = Exp(psi e_z) Exp(theta n) Exp(psi' e_z) with horizontal n the inclination is theta exactly;
// at theta = 1e-9, R33 rounds to 1 and acos gives 0, while the required accuracy is 1e-12
// relative (R13, R23 carry theta to a few u relative).
TEST(Inclination, EqualsAcosR33AndIsAccurateNearVertical) {
  Rng rng(161);
  for (int k = 0; k < 1000; ++k) {
    const double theta = rng.uniform(0.1, 3.0);
    const double phi = rng.uniform(0, 2 * kPi);
    const Vec3 n(std::cos(phi), std::sin(phi), 0.0);
    const Mat3 R = so3::Exp(rng.uniform(-kPi, kPi) * Vec3::UnitZ()) * so3::Exp(theta * n) *
                   so3::Exp(rng.uniform(-kPi, kPi) * Vec3::UnitZ());
    EXPECT_NEAR(inclination(R), std::acos(R(2, 2)), 1e-14);
    EXPECT_NEAR(inclination(R), theta, 1e-14);
  }
  for (double theta : {1e-9, 1e-12, 1e-15}) {
    const Mat3 R = so3::Exp(0.7 * Vec3::UnitZ()) * so3::Exp(theta * Vec3(0.6, 0.8, 0.0)) *
                   so3::Exp(-1.9 * Vec3::UnitZ());
    EXPECT_NEAR(inclination(R), theta, 1e-12 * theta) << "theta " << theta;
  }
  EXPECT_EQ(inclination(Mat3::Identity()), 0.0);
}

// tau2 (eq. 67): the body-frame form is the world-frame form conjugated into the body frame,
// [[tau2_body]] = R^T [[tau2_world]] R (as matrices), and the two coincide at R = I (docs/paper-gaps.md).
// Tolerance 1e-15 absolute (|tau2| <= C2 |eps| ~ 0.05, products of O(1) rotations).
// Also its direction and size as printed: tau2_world is perpendicular to R e_z and to eps, along
// +(R e_z) x eps (the rotation that turns the thrust axis toward eps), of magnitude
// C2 exp(-|eps|^2 / l2) |(R e_z) x eps| (|tau2 . eps| <= ~u |tau2| |eps| ~ 1e-16: tolerance 1e-14).
TEST(Tau2, BodyFormIsWorldFormConjugatedIntoBody) {
  const Gains g;
  Rng rng(171);
  for (int k = 0; k < 1000; ++k) {
    const Mat3 R = random_attitude(rng);
    const Vec3 eps = uniform_vec(rng, -10, 10);
    const Vec3 tw = tau2(g, R, eps, Tau2Frame::world);
    const Vec3 tb = tau2(g, R, eps, Tau2Frame::body);
    EXPECT_LE((so3::hat(tb) - R.transpose() * so3::hat(tw) * R).norm(), 1e-15);
    EXPECT_NEAR(tw.dot(R.col(2)), 0.0, 1e-15);
    EXPECT_NEAR(tw.dot(eps), 0.0, 1e-14);
    EXPECT_GE(tw.dot(R.col(2).cross(eps)), 0.0);
    // magnitude C2 exp(-|eps|^2/l2) |R e_z x eps|
    EXPECT_NEAR(tw.norm(),
                g.C2 * std::exp(-eps.squaredNorm() / g.l2) * R.col(2).cross(eps).norm(), 1e-15);
    const Vec3 tw_I = tau2(g, Mat3::Identity(), eps, Tau2Frame::world);
    const Vec3 tb_I = tau2(g, Mat3::Identity(), eps, Tau2Frame::body);
    EXPECT_EQ(tw_I, tb_I);
  }
}

// tau1 (eq. 65) points toward the identity (Log(R) . tau1 < 0 for R != I), and equals
// -C1 exp(-||[[Log R]]||_F^2 / l1) Log R with the Frobenius norm of the matrix [[Log R]] (not the
// vector norm: the two differ by a factor 2 in the exponent, i.e. by exp(-theta^2/l1) ~ 0.1-0.9
// here). Tolerance 1e-14 relative.
TEST(Tau1, PointsTowardIdentityWithFrobeniusGaussian) {
  Gains g;
  g.C1 = 2.0;
  g.l1 = 1.3;
  Rng rng(181);
  for (int k = 0; k < 1000; ++k) {
    const Mat3 R = so3::Exp(rng.uniform(1e-3, 3.0) * rng.unit_vector());
    const Vec3 L = so3::Log(R);
    const Vec3 t1 = tau1(g, R);
    EXPECT_LT(L.dot(t1), 0.0);
    const double nF = so3::hat(L).norm();
    const Vec3 expected = -g.C1 * std::exp(-nF * nF / g.l1) * L;
    EXPECT_LE((t1 - expected).norm(), 1e-14 * expected.norm());
  }
  EXPECT_EQ(tau1(g, Mat3::Identity()), Vec3::Zero());
}

// ----------------------------------------------------------------------------------------------
// SO(3)-VARP, eqs. (16)-(25).

So3VarpParams varp_params(Rng& rng) {
  So3VarpParams P;
  P.mu = 0.7;
  VarpAttitude target;  // attractive
  target.R = random_attitude(rng);
  target.Ca = 1.5;
  target.la = 0.8;
  VarpAttitude obstacle;  // repulsive (C_r >> C_a)
  obstacle.R = random_attitude(rng);
  obstacle.Cr = 3.0;
  obstacle.lr = 0.4;
  obstacle.Ca = 0.2;
  obstacle.la = 1.5;
  P.attitudes = {target, obstacle};
  return P;
}

/// A random attitude whose distance to every attitude of P is away from 0 and from the cut locus
/// (angle in [0.1, 2.8] rad), where V is smooth.
Mat3 smooth_point(Rng& rng, const So3VarpParams& P) {
  for (;;) {
    const Mat3 R = random_attitude(rng);
    bool ok = true;
    for (const auto& a : P.attitudes) {
      const double ang = so3::angle(R.transpose() * a.R);
      ok = ok && ang > 0.1 && ang < 2.8;
    }
    if (ok) return R;
  }
}

/// d/ds V(R Exp(s X)) at s = 0: central differences D(s), Richardson-extrapolated.
double directional_derivative(const So3VarpParams& P, const Mat3& R, const Vec3& X) {
  auto D = [&](double s) {
    return (so3_varp_potential(P, R * so3::Exp(s * X)) -
            so3_varp_potential(P, R * so3::Exp(-s * X))) / (2 * s);
  };
  const double s = 1e-4;
  return (4.0 * D(s / 2) - D(s)) / 3.0;
}

// so3_varp_gradient is the left-translated Riemannian gradient of so3_varp_potential in the
// Frobenius metric of eq. (3): for f(s) = V(R Exp(s e_i)), f'(0) = <[[g]], [[e_i]]>_F = 2 g_i.
// Central difference with Richardson extrapolation, (4 D(s/2) - D(s)) / 3 with s = 1e-4:
// truncation O(s^4 |f^(5)|) (|f^(5)| ~ C / (l d^4) <= ~1e5 at the closest allowed distance d = 0.14)
// ~ 1e-11, round-off ~ 3 u |V| / s ~ 1e-11; tolerance 1e-9. (Plain central differences at s = 1e-5
// are off by 1e-8 at d = 0.14, where |f'''| ~ C / (l d^2) ~ 400.) A gradient off by the factor 2 (vector vs Frobenius metric) or of the wrong
// sign fails by O(|g|) ~ 0.1-1.
TEST(So3Varp, GradientMatchesFiniteDifferenceOfPotential) {
  Rng rng(191);
  for (int trial = 0; trial < 20; ++trial) {
    const So3VarpParams P = varp_params(rng);
    for (int k = 0; k < 20; ++k) {
      const Mat3 R = smooth_point(rng, P);
      const Vec3 g = so3_varp_gradient(P, R);
      for (int i = 0; i < 3; ++i) {
        const double fd = directional_derivative(P, R, Vec3::Unit(i));
        EXPECT_NEAR(fd, 2.0 * g[i], 1e-9) << "trial " << trial << " k " << k << " i " << i;
      }
    }
  }
}

// Energy E = |W|^2 + V(R) of the exact flow (eq. 16) with alpha = 0 decays at the rate
// dE/dt = 2 W.Wdot + d/ds V(R Exp(s W))|_0 = -2 mu |W|^2 (the second term by the extrapolated
// central difference above, tolerance 1e-9 as there). With alpha != 0 the self-propulsion alpha chi/||chi||_F (unit Frobenius
// norm) adds 2 W . alpha W / (sqrt(2) |W|) = sqrt(2) alpha |W|.
TEST(So3Varp, EnergyDerivativeIsMinusTwoMuOmegaSquared) {
  Rng rng(192);
  for (int trial = 0; trial < 20; ++trial) {
    So3VarpParams P = varp_params(rng);
    for (int k = 0; k < 20; ++k) {
      const Mat3 R = smooth_point(rng, P);
      const Vec3 W = uniform_vec(rng, -1, 1);
      const double dV = directional_derivative(P, R, W);
      P.alpha = 0.0;
      const double dE = 2.0 * W.dot(so3_varp_Wdot(P, R, W)) + dV;
      EXPECT_NEAR(dE, -2.0 * P.mu * W.squaredNorm(), 1e-9);
      P.alpha = 0.9;
      const double dE_alpha = 2.0 * W.dot(so3_varp_Wdot(P, R, W)) + dV;
      EXPECT_NEAR(dE_alpha, -2.0 * P.mu * W.squaredNorm() + std::sqrt(2.0) * P.alpha * W.norm(),
                  1e-9);
      // and E is the documented |W|^2 + V
      EXPECT_EQ(so3_varp_energy(P, R, W), W.squaredNorm() + so3_varp_potential(P, R));
    }
  }
}

// At zero distance eq. (25) is 0/0: the gradient must be finite. At R = R_j the term of R_j
// contributes nothing (the value documented), so the gradient equals that of the other attitudes;
// next to R_j (distance 1e-12) the cone exp(-d/l) has a gradient of magnitude C/(sqrt(2) l)
// (|Log| / d = 1/sqrt(2)): finite and bounded, to 1e-9 relative (exp(-d/l) = 1 - 1e-12).
// The angular acceleration at rest (W = 0, where chi/||chi|| is 0/0) is finite too.
TEST(So3Varp, GradientIsFiniteAtZeroDistance) {
  Rng rng(193);
  const So3VarpParams P = varp_params(rng);
  So3VarpParams only_obstacle = P;
  only_obstacle.attitudes = {P.attitudes[1]};
  const Mat3 Rt = P.attitudes[0].R;
  const Vec3 g = so3_varp_gradient(P, Rt);
  EXPECT_TRUE(g.allFinite());
  EXPECT_EQ(g, so3_varp_gradient(only_obstacle, Rt));
  So3VarpParams only_target = P;
  only_target.attitudes = {P.attitudes[0]};
  EXPECT_EQ(so3_varp_gradient(only_target, Rt), Vec3::Zero());
  const Mat3 Rnear = Rt * so3::Exp(1e-12 / std::sqrt(2.0) * Vec3(0.0, 0.6, 0.8));
  const Vec3 gnear = so3_varp_gradient(only_target, Rnear);
  EXPECT_TRUE(gnear.allFinite());
  const auto& a = P.attitudes[0];
  EXPECT_NEAR(gnear.norm(), a.Ca / (std::sqrt(2.0) * a.la), 1e-9 * a.Ca / a.la);
  EXPECT_TRUE(so3_varp_Wdot(P, Rt, Vec3::Zero()).allFinite());
  So3VarpParams prop = P;
  prop.alpha = 1.0;
  EXPECT_TRUE(so3_varp_Wdot(prop, Rt, Vec3::Zero()).allFinite());
}

}  // namespace
