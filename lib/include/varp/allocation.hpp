// Rotor allocation: squared rotor speeds that produce a commanded body torque and the thrust of
// the throttle eta, eq. (49) completed with eq. (52).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "varp/plant.hpp"
#include "varp/vehicle.hpp"

namespace varp {

/// Departure from the paper (NOTES.md): eq. (49) has the base term w_ss^2 / R33, i.e. thrust for
/// eta = 1 only. The thrust actually applied in eq. (61) is eta M g / R33 (eq. 52), so the base
/// here is eta w_ss^2 / R33; with eta = 1 this is eq. (49) exactly.
///   w1^2 = base - tau_y/(2br) - tau_z/(4 gamma)
///   w2^2 = base - tau_x/(2br) + tau_z/(4 gamma)
///   w3^2 = base + tau_y/(2br) - tau_z/(4 gamma)
///   w4^2 = base + tau_x/(2br) + tau_z/(4 gamma)
/// Precondition: R33 > 0. The result may have negative entries (not realizable).
inline Vec4 allocate_squared(const VehicleParams& p, const Vec3& tau_B, double eta, double R33) {
  const double wss2 = p.mass * p.g / (2.0 * p.b);  // eq. (38)
  const double base = eta * wss2 / R33;            // eq. (49) with eq. (52)
  const double kxy = 1.0 / (2.0 * p.b * p.r);
  const double kz = 1.0 / (4.0 * p.gamma);
  return Vec4(base - kxy * tau_B.y() - kz * tau_B.z(), base - kxy * tau_B.x() + kz * tau_B.z(),
              base + kxy * tau_B.y() - kz * tau_B.z(), base + kxy * tau_B.x() + kz * tau_B.z());
}

/// Rotor speeds from squared speeds: sqrt where w^2 >= 0; NaN marks an unrealizable rotor.
inline Vec4 rotor_speeds(const Vec4& w2) {
  Vec4 w;
  for (int i = 0; i < 4; ++i) w[i] = w2[i] >= 0.0 ? std::sqrt(w2[i]) : std::nan("");
  return w;
}

}  // namespace varp
