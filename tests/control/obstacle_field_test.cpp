// The repulsive half of the VARP field (repulsive_field.hpp, docs/obstacles.md):
//  - the steering vector f is minus the gradient of the potential U (central differences);
//  - the laws with repulsive elements steer along f and throttle on eps_z + f_rep,z / C2, with f
//    found by differences of U (not by the code under test); without repulsive elements they are
//    eqs. (63), (67) bit for bit, and with Cr = 0 obstacles to round-off;
//  - the forbidden-attitude push is minus the Riemannian gradient of V_r (differences on SO(3)
//    along R Exp(h e_i)) and increases the distance d of eq. (3);
//  - the clearance on a chord and the entry into an obstacle equal their closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "varp/control/repulsive_field.hpp"
#include "varp/control/so3_varp_full_law.hpp"
#include "varp/control/varp_law.hpp"
#include "varp/lie/so3.hpp"
#include "varp/model/obstacles.hpp"

namespace varp {
namespace obstacle_field_test {

std::vector<Sphere> three_spheres() {
  return {Sphere{Vec3(3.0, 0.2, 0.1), 0.5, 0.1, 0.5}, Sphere{Vec3(-1.0, 2.0, 1.5), 0.8, 0.3, 0.25},
          Sphere{Vec3(1.0, -2.0, -0.5), 0.3, 0.05, 1.2}};
}

Vec3 random_point(std::mt19937_64& r, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  return Vec3(u(r), u(r), u(r));
}

/// -grad U by central differences (step h in each axis).
Vec3 minus_grad_U(const Gains& g, const std::vector<Sphere>& sp, double br, const Vec3& q, const Vec3& q_t) {
  const double h = 1e-5;
  Vec3 f;
  for (int i = 0; i < 3; ++i) {
    Vec3 a = q, b = q;
    a[i] += h;
    b[i] -= h;
    f[i] = -(positional_potential(g, sp, br, a, q_t) - positional_potential(g, sp, br, b, q_t)) / (2.0 * h);
  }
  return f;
}

/// A point outside every sphere (clearance > 0.05 m): the field is smooth there.
Vec3 outside_point(std::mt19937_64& r, const std::vector<Sphere>& sp, double br) {
  for (;;) {
    const Vec3 q = random_point(r, 4.0);
    if (min_clearance(sp, br, q).m > 0.05) return q;
  }
}

TEST(ObstacleField, SteeringVectorIsMinusTheGradientOfThePotential) {
  std::mt19937_64 r(7);
  Gains g;
  const auto sp = three_spheres();
  const double br = 0.33;
  for (int k = 0; k < 50; ++k) {
    const Vec3 q = outside_point(r, sp, br), q_t = random_point(r, 6.0);
    const Vec3 f = steering_field(g, sp, br, q, q_t), fd = minus_grad_U(g, sp, br, q, q_t);
    EXPECT_LT((f - fd).norm(), 1e-7 * (1.0 + f.norm())) << "q = " << q.transpose();
    // The repulsive part points away from the obstacles: it raises the distance to the nearest.
    const Vec3 push = obstacle_push(sp, br, q);
    const Clearance c = min_clearance(sp, br, q);
    const Vec3 n = (q - sp[static_cast<std::size_t>(c.obstacle)].c_W).normalized();
    if (c.m < 0.3) {
      EXPECT_GT(push.dot(n), 0.0);
    }
  }
}

/// A random state of a flight: a tilt and yaw, a rate, a position outside the spheres.
struct RandomState {
  Mat3 R;
  Vec3 W, q, v, q_t;
};
RandomState random_state(std::mt19937_64& r, const std::vector<Sphere>& sp, double br) {
  RandomState s;
  s.R = so3::Exp(random_point(r, 0.5));
  s.W = random_point(r, 0.3);
  s.q = outside_point(r, sp, br);
  s.v = random_point(r, 0.5);
  s.q_t = random_point(r, 6.0);
  return s;
}

// Without repulsive elements the law is eq. (63) and eq. (61) with (65), (67), to the bit; with
// obstacles of strength 0 it is the same to round-off.
TEST(ObstacleField, WithoutRepulsionTheLawIsEquations63And67BitForBitAndToRoundOffWithCrZero) {
  std::mt19937_64 r(11);
  const auto sp = three_spheres();
  for (const Tau2Frame frame : {Tau2Frame::world, Tau2Frame::body}) {
    VarpLaw law;
    law.tau2_frame = frame;
    VarpLaw zero = law;
    zero.field.spheres = sp;
    for (auto& o : zero.field.spheres) o.Cr = 0.0;
    zero.field.body_radius_m = 0.33;
    ASSERT_FALSE(zero.field.empty());
    // Many states: the field's form C2 G eps + f_rep rounds differently from C2 G (R e_z x eps) in
    // about one sum in ten, so a law that took the field's path without obstacles shows here.
    for (int k = 0; k < 1000; ++k) {
      const RandomState s = random_state(r, sp, 0.33);
      const Vec3 eps = s.q_t - s.q;
      const LawCommand c = law.command(s.R, s.W, s.q, s.v, {}, s.q_t);
      EXPECT_EQ(c.eta, std::exp(law.gains.Ceta * eps.z()));  // eq. (63)
      const Vec3 Wdot = -law.gains.mu * s.W + tau1(law.gains, s.R) + tau2(law.gains, s.R, eps, frame);
      for (int i = 0; i < 3; ++i) EXPECT_EQ(c.Wdot[i], Wdot[i]);
      const LawCommand z = zero.command(s.R, s.W, s.q, s.v, {}, s.q_t);
      EXPECT_NEAR(z.eta, c.eta, 4e-16 * c.eta);
      EXPECT_LT((z.Wdot - c.Wdot).norm(), 1e-15 * (1.0 + c.Wdot.norm()));
    }
  }
}

// With obstacles the law steers along f = -grad U (found by differences of U here): tau_2 =
// [[(R e_z) x f]] (world) or [[e_z x R^T f]] (body), the damped law along f with eps - kv v in the
// attractive part; the throttle is exp(C_eta (steer_z + f_rep,z / C2)).
TEST(ObstacleField, TheLawsSteerAlongMinusGradUAndThrottleOnTheVerticalPush) {
  std::mt19937_64 r(13);
  const auto sp = three_spheres();
  const double br = 0.33;
  for (const double kv : {0.0, 4.0}) {
    for (const Tau2Frame frame : {Tau2Frame::world, Tau2Frame::body}) {
      VarpLaw law;
      law.kv = kv;
      law.tau2_frame = frame;
      law.field.spheres = sp;
      law.field.body_radius_m = br;
      const Gains& g = law.gains;
      for (int k = 0; k < 20; ++k) {
        const RandomState s = random_state(r, sp, br);
        const Vec3 eps = s.q_t - s.q;
        const double G = std::exp(-eps.squaredNorm() / g.l2);
        const Vec3 f_rep = minus_grad_U(g, sp, br, s.q, s.q_t) - g.C2 * G * eps;
        const Vec3 f = g.C2 * G * (eps - kv * s.v) + f_rep;
        const Vec3 t2 = frame == Tau2Frame::world ? Vec3(s.R.col(2).cross(f))
                                                  : Vec3(Vec3::UnitZ().cross(s.R.transpose() * f));
        const Vec3 Wdot = -g.mu * s.W + tau1(g, s.R) + t2;
        const LawCommand c = law.command(s.R, s.W, s.q, s.v, {}, s.q_t);
        EXPECT_LT((c.Wdot - Wdot).norm(), 1e-8 * (1.0 + Wdot.norm())) << "kv " << kv;
        const double steer_z = eps.z() - kv * s.v.z();
        EXPECT_NEAR(std::log(c.eta) / g.Ceta, steer_z + f_rep.z() / g.C2, 1e-6 * (1.0 + std::fabs(f_rep.z() / g.C2)));
      }
    }
  }
  // so3-varp-full drives its reference with the same field (at R_m = R when e = 0).
  So3VarpFullLaw full;
  full.field.spheres = sp;
  full.field.body_radius_m = br;
  VarpLaw paper;
  paper.field = full.field;
  const RandomState s = random_state(r, sp, br);
  VecN<6> z = full.initial_extras(s.W);
  const LawCommand a = full.command(s.R, s.W, s.q, s.v, z, s.q_t), b = paper.command(s.R, s.W, s.q, s.v, {}, s.q_t);
  EXPECT_EQ(a.eta, b.eta);
  EXPECT_LT((a.Wdot - b.Wdot).norm(), 1e-15 * (1.0 + b.Wdot.norm()));
}

/// U of docs/obstacles.md written out here, independent of repulsive_field.hpp:
///   U(q) = -C2 l2 / 2 exp(-|q_t - q|^2 / l2) + sum_j Cr_j lr_j exp(-s_j / lr_j),
///   s_j = |q - c_j| - radius_j - body_radius (the clearance).
double documented_U(double C2, double l2, const std::vector<Sphere>& sp, double br, const Vec3& q, const Vec3& q_t) {
  const double e2 = (q_t - q).squaredNorm();
  double U = -0.5 * C2 * l2 * std::exp(-e2 / l2);
  for (const Sphere& o : sp) {
    const double s = std::sqrt((q - o.c_W).squaredNorm()) - o.radius_m - br;
    U += o.Cr * o.lr_m * std::exp(-s / o.lr_m);
  }
  return U;
}

// The law's field force against -grad of the documented U (central differences, h = 1e-5): at
// R = I, W = 0 the paper's law (kv = 0, world frame) commands Wdot = e_z x f, so f_x = Wdot_y,
// f_y = -Wdot_x; the throttle gives f_rep,z = C2 (ln(eta) / C_eta - eps_z), and f_z = C2 G eps_z +
// f_rep,z (eqs. 63, 67 with the field).
TEST(ObstacleField, TheLawsFieldForceIsMinusTheGradientOfTheDocumentedPotential) {
  std::mt19937_64 r(23);
  const auto sp = three_spheres();
  const double br = 0.33, h = 1e-5;
  VarpLaw law;
  law.field.spheres = sp;
  law.field.body_radius_m = br;
  const Gains& g = law.gains;
  for (int k = 0; k < 40; ++k) {
    const Vec3 q = outside_point(r, sp, br), q_t = random_point(r, 6.0);
    Vec3 fd;
    for (int i = 0; i < 3; ++i) {
      Vec3 a = q, b = q;
      a[i] += h;
      b[i] -= h;
      fd[i] = -(documented_U(g.C2, g.l2, sp, br, a, q_t) - documented_U(g.C2, g.l2, sp, br, b, q_t)) / (2.0 * h);
    }
    const LawCommand c = law.command(Mat3::Identity(), Vec3::Zero(), q, Vec3::Zero(), {}, q_t);
    const Vec3 eps = q_t - q;
    const double G = std::exp(-eps.squaredNorm() / g.l2);
    const Vec3 f_law(c.Wdot.y(), -c.Wdot.x(), g.C2 * G * eps.z() + g.C2 * (std::log(c.eta) / g.Ceta - eps.z()));
    EXPECT_LT((f_law - fd).norm(), 1e-7 * (1.0 + fd.norm())) << "q = " << q.transpose();
    EXPECT_NEAR(c.Wdot.z(), 0.0, 1e-15);  // e_z x f has no vertical part
  }
}

double forbidden_potential(const So3VarpParams& P, const Mat3& R) { return so3_varp_potential(P, R); }

// V_r(R) = sum_k Cr exp(-d(R, R_k) / lr): along R Exp(h e_i) its derivative is <grad, e_i> =
// 2 grad_i (the metric <chi, chi> = 2 |W|^2 of eq. 3), grad = so3_varp_gradient; the law's push
// -grad increases the distance to the forbidden attitude.
TEST(ForbiddenAttitude, PushIsMinusTheRiemannianGradientAndIncreasesTheDistance) {
  std::mt19937_64 r(17);
  const So3VarpParams P = forbidden_attitudes({Vec3(0.3, 0.1, 0.0), Vec3(-0.2, 0.4, 0.5)}, 1.0, 0.2);
  const double h = 1e-6;
  for (int k = 0; k < 30; ++k) {
    const Mat3 R = so3::Exp(random_point(r, 0.8));
    const Vec3 grad = so3_varp_gradient(P, R);
    for (int i = 0; i < 3; ++i) {
      const Vec3 e = Vec3::Unit(i);
      const double dV = (forbidden_potential(P, R * so3::Exp(h * e)) - forbidden_potential(P, R * so3::Exp(-h * e))) /
                        (2.0 * h);
      EXPECT_NEAR(dV, 2.0 * grad[i], 1e-6 * (1.0 + std::fabs(dV)));
    }
    // One forbidden attitude alone: a small step along -grad moves away from it.
    So3VarpParams one = P;
    one.attitudes.resize(1);
    const Vec3 g1 = so3_varp_gradient(one, R);
    const double d0 = so3::dist(R, one.attitudes[0].R);
    if (g1.norm() > 0.0) {
      EXPECT_GT(so3::dist(R * so3::Exp(-1e-4 * g1.normalized()), one.attitudes[0].R), d0);
    }
  }
  // In the law: the angular acceleration gains exactly -grad.
  VarpLaw with, without;
  with.field.forbidden = P;
  const Mat3 R = so3::Exp(Vec3(0.2, 0.0, 0.1));
  const Vec3 q(0, 0, 0), q_t(3, 1, 0.5), W(0.1, 0, 0), v(0, 0, 0);
  const Vec3 dW = with.command(R, W, q, v, {}, q_t).Wdot - without.command(R, W, q, v, {}, q_t).Wdot;
  EXPECT_LT((dW + so3_varp_gradient(P, R)).norm(), 1e-15);
}

// min over the chord of |a + u (b - a) - c| - rho against a dense sampling, and the entry fraction
// against bisection on the clearance along the chord.
TEST(ObstacleGeometry, ChordClearanceAndEntryAreTheirClosedForms) {
  std::mt19937_64 r(19);
  const auto sp = three_spheres();
  const double br = 0.33;
  int entries = 0;
  for (int k = 0; k < 200; ++k) {
    const Vec3 a = sp[static_cast<std::size_t>(k % 3)].c_W + random_point(r, 1.5), b = a + random_point(r, 2.0);
    const Clearance c = min_clearance_on_chord(sp, br, a, b);
    double best = 1e300;
    for (int i = 0; i <= 20000; ++i) best = std::min(best, min_clearance(sp, br, a + (i / 20000.0) * (b - a)).m);
    EXPECT_LE(c.m, best + 1e-12);
    EXPECT_GT(c.m, best - 1e-6);
    EXPECT_NEAR(min_clearance(sp, br, a + c.u * (b - a)).m, c.m, 1e-12);
    for (const Sphere& o : sp) {
      const auto s_at = [&](double u) { return clearance(o, br, a + u * (b - a)); };
      const double ue = chord_entry(o, br, a, b);
      const double um = nearest_on_segment(a, b, o.c_W);
      if (s_at(0.0) <= 0.0) {
        EXPECT_EQ(ue, 0.0);
      } else if (s_at(um) >= 0.0) {
        EXPECT_EQ(ue, 1.0);
      } else {
        ++entries;
        double lo = 0.0, hi = um;  // s > 0 at lo, < 0 at hi
        for (int i = 0; i < 200; ++i) (s_at(0.5 * (lo + hi)) > 0.0 ? lo : hi) = 0.5 * (lo + hi);
        EXPECT_NEAR(ue, lo, 1e-12);
      }
    }
  }
  EXPECT_GT(entries, 20);
}

}  // namespace obstacle_field_test
}  // namespace varp
