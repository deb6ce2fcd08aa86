// Lie-Euler ("Lie-group fEul"), eqs. (59)-(60): R_{k+1} = R_k Exp(h xi_k), x_{k+1} = x_k + h xdot_k.
// Order 1; keeps R on SO(3) to round-off.
#pragma once

#include "varp/integrators/concepts.hpp"

namespace varp {

struct LieEuler {
  static constexpr int order = 1;
  static constexpr int stages = 1;
  static constexpr const char* name = "lie-euler";

  template <class Sys>
  void do_step(const Sys& sys, typename Sys::state_type& s, double t, double h) {
    typename Sys::deriv_type d;
    sys(s, t, d);
    s.R = s.R * so3::Exp(h * d.xi);  // eq. (59)
    s.x += h * d.x;                  // eq. (60)
  }
};

/// Naive embedded Euler, eq. (58): R_{k+1} = R_k + h R_k [[xi_k]]. The negative control: it leaves
/// SO(3) (||R^T R - I|| grows like k h^2 |xi|^2), which the tests measure.
struct EulerEmbedded {
  static constexpr int order = 1;
  static constexpr int stages = 1;
  static constexpr const char* name = "euler-embedded";

  template <class Sys>
  void do_step(const Sys& sys, typename Sys::state_type& s, double t, double h) {
    typename Sys::deriv_type d;
    sys(s, t, d);
    s.R = s.R + h * s.R * so3::hat(d.xi);  // eq. (58)
    s.x += h * d.x;
  }
};

}  // namespace varp
