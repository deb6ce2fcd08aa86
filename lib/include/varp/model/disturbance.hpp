// Impulsive disturbances, eqs. (71)-(72): F_imp(t) = f (U(t - T_hit) - U(t - T_hit - dT_hit)).
#pragma once

#include <limits>
#include <vector>

#include "varp/lie/types.hpp"

namespace varp {

struct Impulse {
  double t_hit = 0.0;     // T_hit (s)
  double duration = 0.0;  // dT_hit (s); the paper uses one sampling interval h (eq. 72)
  Vec3 F = Vec3::Zero();  // (f_x, f_y, f_z) (N), world frame; the paper draws each in [-3.25, 3.25]
};

/// Sum of the active impulses at t (right-continuous: active on [T_hit, T_hit + dT_hit)).
inline Vec3 impulse_force(const std::vector<Impulse>& imps, double t) {
  Vec3 F = Vec3::Zero();
  for (const auto& i : imps)
    if (t >= i.t_hit && t < i.t_hit + i.duration) F += i.F;
  return F;
}

/// The first onset or end of an impulse strictly after t (+inf if none): a discontinuity of the
/// right-hand side that integrators must step onto exactly.
inline double impulse_next_event(const std::vector<Impulse>& imps, double t) {
  double next = std::numeric_limits<double>::infinity();
  for (const auto& i : imps) {
    if (i.t_hit > t && i.t_hit < next) next = i.t_hit;
    const double end = i.t_hit + i.duration;
    if (end > t && end < next) next = end;
  }
  return next;
}

}  // namespace varp
