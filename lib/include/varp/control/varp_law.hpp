// double-varp (eqs. 61-69, the paper's law, kv = 0) and double-varp-damped (kv > 0): the law of
// the catalog. See law.hpp for the law contract.
#pragma once

#include <cmath>
#include <string>

#include "varp/control/law.hpp"
#include "varp/control/repulsive_field.hpp"
#include "varp/model/allocation.hpp"

namespace varp {

/// double-varp (kv = 0, eqs. 61-69 exactly) and double-varp-damped (kv > 0).
/// Damped variant (the natural fix for the missing velocity feedback, like the friction -beta v of Levine's
/// eq. 5): the positional potential steers along eps - kv v instead of eps, in tau_2
///   tau_2 = C2 exp(-|eps|^2 / l2) [[(R e_z) x (eps - kv v)]]   (the Gaussian still of |eps|),
/// and the throttle follows the same vector's vertical component,
///   eta = exp(C_eta (eps_z - kv v_z)),
/// so one gain damps both the horizontal channel (which has no velocity feedback otherwise) and
/// the vertical one (undamped without drag: s^2 + g C_eta at Gamma = 0).
/// With repulsive elements (obstacles, forbidden attitudes: repulsive_field.hpp) the steering vector
/// becomes the field f = C2 G (eps - kv v) + f_rep and VARP_1 gains -L_R grad V_r; without any, the
/// code path is the attractive one above, bit for bit.
struct VarpLaw {
  static constexpr int kExtra = 0;
  static constexpr bool kNeedsUpright = true;
  VehicleParams model;
  Gains gains;
  Tau2Frame tau2_frame = Tau2Frame::world;
  double kv = 0.0;  // (s); 0 = the paper's law
  RepulsiveField field;  // obstacles and forbidden attitudes (docs/obstacles.md); empty = none

  LawCommand command(const Mat3& R, const Vec3& W, const Vec3& q, const Vec3& v, const VecN<0>&,
                     const Vec3& q_t, VecN<0>* = nullptr) const {
    const Vec3 eps = q_t - q;  // eq. (62)
    LawCommand c;
    c.varp = true;
    if (!field.empty()) {
      const FieldCommand fc = field_command(gains, field, R, W, q, eps, kv == 0.0 ? eps : Vec3(eps - kv * v),
                                            tau2_frame);
      c.eta = fc.eta;
      c.Wdot = fc.Wdot;
    } else if (kv == 0.0) {
      c.eta = throttle(gains, eps);                                 // eq. (63)
      c.Wdot = varp_torques(gains, R, W, eps, tau2_frame).Wdot;    // eq. (61), (65), (67)
    } else {
      const Vec3 steer = eps - kv * v;
      c.eta = std::exp(gains.Ceta * steer.z());
      c.Wdot = -gains.mu * W + tau1(gains, R) + tau2_steer(gains, R, eps, steer, tau2_frame);
    }
    c.base = throttle_base(model, c.eta, R(2, 2));          // eq. (49) with eq. (52)
    c.thrust = c.eta * model.mass * model.g / R(2, 2);      // eq. (52)
    return c;
  }
  VecN<0> initial_extras(const Vec3&) const { return {}; }
  std::string invalid_reason(const VecN<0>&) const { return {}; }
};

}  // namespace varp
