// Spherical obstacles and the clearance of the vehicle to them (docs/obstacles.md).
// The vehicle is a sphere of radius body_radius around its centre of mass q; obstacle j is a
// sphere of centre c_j and radius radius_j. The clearance
//   s_j(q) = |q - c_j| - radius_j - body_radius   (m)
// is positive while the two spheres are apart, zero when they touch, negative when they overlap.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "varp/lie/types.hpp"

namespace varp {

/// One obstacle: a sphere, and the strength and range of its repulsive sub-potential
/// Cr lr exp(-s / lr) (the exponential form of eq. 19, written for R^3 on the clearance s).
struct Sphere {
  Vec3 c_W = Vec3::Zero();  // centre (m), world frame
  double radius_m = 0.0;    // radius (m), > 0
  double Cr = 0.0;          // repulsion strength (rad/s^2: C2 times metres, the units of C2 eps)
  double lr_m = 1.0;        // repulsion range (m), > 0
};

/// s_j(q) = |q - c_j| - radius_j - body_radius (m).
inline double clearance(const Sphere& o, double body_radius_m, const Vec3& q_W) {
  return (q_W - o.c_W).norm() - o.radius_m - body_radius_m;
}

/// The smallest clearance over a set of obstacles, which obstacle has it, and (on a chord) where.
struct Clearance {
  double m = std::numeric_limits<double>::infinity();  // clearance (m); +inf without obstacles
  int obstacle = -1;                                     // 0-based index; -1 without obstacles
  double u = 0.0;  // on a chord: the fraction in [0, 1] from its start where the minimum lies
};

/// min_j s_j(q).
inline Clearance min_clearance(const std::vector<Sphere>& obstacles, double body_radius_m, const Vec3& q_W) {
  Clearance c;
  for (std::size_t j = 0; j < obstacles.size(); ++j) {
    const double s = clearance(obstacles[j], body_radius_m, q_W);
    if (s < c.m) c = Clearance{s, static_cast<int>(j), 0.0};
  }
  return c;
}

/// The fraction u in [0, 1] of the point of the segment a + u (b - a) nearest to c (closed form:
/// the projection of c on the line, clamped to the segment).
inline double nearest_on_segment(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 d = b - a;
  const double dd = d.squaredNorm();
  if (!(dd > 0.0)) return 0.0;
  return std::clamp((c - a).dot(d) / dd, 0.0, 1.0);
}

/// The smallest clearance over the straight chord from a to b (two consecutive accepted positions):
/// min over u in [0, 1] and j of s_j(a + u (b - a)), with the u where it lies. A flight that passes
/// through an obstacle between two accepted states is seen.
inline Clearance min_clearance_on_chord(const std::vector<Sphere>& obstacles, double body_radius_m,
                                        const Vec3& a_W, const Vec3& b_W) {
  Clearance c;
  for (std::size_t j = 0; j < obstacles.size(); ++j) {
    const double u = nearest_on_segment(a_W, b_W, obstacles[j].c_W);
    const double s = clearance(obstacles[j], body_radius_m, a_W + u * (b_W - a_W));
    if (s < c.m) c = Clearance{s, static_cast<int>(j), u};
  }
  return c;
}

/// The first fraction u in [0, 1] of the chord a + u (b - a) at which the clearance to obstacle o
/// reaches 0 (the entry into the inflated sphere of radius radius + body_radius): the smaller root
/// of |a + u d - c|^2 = rho^2, clamped to [0, 1] (0 if a is already inside; 1 if the chord never
/// enters it).
inline double chord_entry(const Sphere& o, double body_radius_m, const Vec3& a_W, const Vec3& b_W) {
  const double rho = o.radius_m + body_radius_m;
  const Vec3 d = b_W - a_W, w = a_W - o.c_W;
  const double A = d.squaredNorm(), B = w.dot(d), C = w.squaredNorm() - rho * rho;
  if (C <= 0.0) return 0.0;
  if (!(A > 0.0) || B >= 0.0) return 1.0;  // no motion, or moving away: the distance only grows
  const double disc = B * B - A * C;
  if (disc < 0.0) return 1.0;
  // Smaller root (-B - sqrt(disc)) / A, written as C / (-B + sqrt(disc)) (no cancellation: B < 0).
  return std::clamp(C / (-B + std::sqrt(disc)), 0.0, 1.0);
}

}  // namespace varp
