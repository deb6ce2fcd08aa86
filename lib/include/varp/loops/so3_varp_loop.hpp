// The pure SO(3)-VARP closed loop, eq. (16), as an integrator system on SO(3) x R^3 (x = W):
//   Rdot = R chi, chi = [[W]],   chidot = alpha chi_hat - mu chi - L_R(grad_R V)   (so3_varp.hpp).
// Autonomous. Smooth except at W = 0 when alpha != 0 (chi_hat = chi/||chi||_F jumps), at each
// attitude R_j (the cone potential exp(-d/l) has no gradient there) and on each R_j's cut locus
// (distance pi, where Log switches branch): order tests keep trajectories away from all three.
// With alpha = 0, E = |W|^2 + V(R) (so3_varp_energy) obeys Edot = -2 mu |W|^2 along the flow.
#pragma once

#include <cmath>

#include "varp/control/so3_varp.hpp"
#include "varp/model/quadcopter_state.hpp"

namespace varp {

struct So3VarpLoop {
  So3VarpParams params;

  using state_type = LieState<3>;
  using deriv_type = LieTangent<3>;

  /// eq. (16) in vector form: xi = W, Wdot = so3_varp_Wdot (no allocation).
  void operator()(const state_type& s, double /*t*/, deriv_type& d) const {
    d.xi = s.x;
    d.x = so3_varp_Wdot(params, s.R, s.x);
  }

  /// Lyapunov energy E = 1/2 <chi, chi> + V(R) = |W|^2 + V(R).
  double energy(const state_type& s) const { return so3_varp_energy(params, s.R, s.x); }
  /// Its exact rate for alpha = 0: -mu <chi, chi> = -2 mu |W|^2 (alpha adds 2 alpha |W| / sqrt 2).
  double energy_rate(const state_type& s) const {
    const double w2 = s.x.squaredNorm();
    return -2.0 * params.mu * w2 + (w2 > 0.0 ? std::sqrt(2.0) * params.alpha * std::sqrt(w2) : 0.0);
  }
};

}  // namespace varp
