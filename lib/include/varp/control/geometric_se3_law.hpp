// geometric-se3 as a law of the toolkit (law.hpp): Lee, Leok, McClamroch (2010) with a hover
// set-point, from geometric_se3.hpp.
#pragma once

#include <cmath>
#include <string>

#include "varp/control/law.hpp"
#include "varp/model/allocation.hpp"
#include "varp/control/geometric_se3.hpp"

namespace varp {

/// geometric-se3: Lee, Leok, McClamroch (2010) with a hover set-point (geometric_se3.hpp).
struct GeometricSe3Law {
  static constexpr int kExtra = 0;
  static constexpr bool kNeedsUpright = false;
  VehicleParams model;
  Se3Gains gains;

  LawCommand command(const Mat3& R, const Vec3& W, const Vec3& q, const Vec3& v, const VecN<0>&,
                     const Vec3& q_t, VecN<0>* = nullptr) const {
    const Se3Command s = se3_command(gains, model.mass, model.g, model.inertia(), R, W, q, v, q_t);
    LawCommand c;
    c.varp = false;
    c.tau = s.M;
    c.thrust = s.f;
    c.base = thrust_base(model, s.f);
    c.eta = s.f * R(2, 2) / (model.mass * model.g);
    return c;
  }
  VecN<0> initial_extras(const Vec3&) const { return {}; }
  std::string invalid_reason(const VecN<0>&) const { return {}; }
};

}  // namespace varp
