// Crouch-Grossman method of order 3 ("cg3"): a commutator-free Lie-group Runge-Kutta method that
// composes exponentials of frozen vector fields instead of solving for dexp^-1.
//
// Coefficients: P. E. Crouch & R. Grossman, "Numerical integration of ordinary differential
// equations on manifolds", J. Nonlinear Sci. 3 (1993) 1-33; the same 3-stage method is listed in
// B. Owren & A. Marthinsen, "Runge-Kutta methods adapted to manifolds and based on rigid frames",
// BIT 39 (1999) 116-142, and in Hairer, Lubich & Wanner, Geometric Numerical Integration, 2nd ed.,
// Sec. IV.8.1:
//   c = (0, 3/4, 17/24),  a21 = 3/4,  a31 = 119/216,  a32 = 17/108,  b = (13/51, -2/3, 24/17).
// They satisfy the classical order-3 conditions (sum b = 1, sum b c = 1/2, sum b c^2 = 1/3,
// sum b a c = 1/6) and the extra Crouch-Grossman condition of order 3 on a non-commutative group,
// sum_i b_i^2 c_i + 2 sum_{i<j} b_i c_i b_j = 1/3; the tests verify the order numerically.
//
// For Y' = A(Y) Y the method is Y_i = exp(h a_{i,i-1} F_{i-1}) ... exp(h a_i1 F_1) Y0; for the
// right-trivialised Rdot = R [[xi]] (Y = R^T, A = -[[xi]]) the factors appear in the opposite
// order:
//   R_i = R0 Exp(h a_i1 xi_1) Exp(h a_i2 xi_2) ... Exp(h a_{i,i-1} xi_{i-1}),
//   R1  = R0 Exp(h b_1 xi_1) Exp(h b_2 xi_2) Exp(h b_3 xi_3),
// with the Euclidean part (a commutative group) advanced by the same tableau.
#pragma once

#include <algorithm>

#include "varp/integrators/steppers/rkmk.hpp"
#include "varp/integrators/concepts.hpp"
#include "varp/lie/so3.hpp"

namespace varp {

/// Contract: do_step(sys, x, t, h). Precondition: the vector field is smooth on (t, t + h) (stage
/// times clamped below sys.next_event(t), as in rkmk.hpp). Postcondition: x holds the order-3
/// approximation at t + h; x.R changes only by right-multiplication with Exp (increment form,
/// rkmk.hpp; stays on SO(3) to round-off). Cost: 3 field evaluations and 6 Exp per step, no
/// dexp^-1, no allocation.
struct Cg3 {
  static constexpr const char* name = "cg3";
  static constexpr int order = 3;
  static constexpr int stages = 3;

  static constexpr double c2 = 3.0 / 4.0, c3 = 17.0 / 24.0;
  static constexpr double a21 = 3.0 / 4.0, a31 = 119.0 / 216.0, a32 = 17.0 / 108.0;
  static constexpr double b1 = 13.0 / 51.0, b2 = -2.0 / 3.0, b3 = 24.0 / 17.0;

  template <class Sys>
  void do_step(const Sys& sys, typename Sys::state_type& s, double t, double h) const {
    const double t_lim = detail::stage_time_limit(sys, t);
    typename Sys::deriv_type d1, d2, d3;
    typename Sys::state_type y;
    sys(s, t, d1);
    y.R = detail::compose_exp(s.R, (h * a21) * d1.xi);
    y.x = s.x + (h * a21) * d1.x;
    sys(y, std::min(t + c2 * h, t_lim), d2);
    y.R = detail::compose_exp(detail::compose_exp(s.R, (h * a31) * d1.xi), (h * a32) * d2.xi);
    y.x = s.x + h * (a31 * d1.x + a32 * d2.x);
    sys(y, std::min(t + c3 * h, t_lim), d3);
    // R1 = R0 Exp(h b1 xi1) Exp(h b2 xi2) Exp(h b3 xi3), each factor in increment form (rkmk.hpp).
    s.R = detail::compose_exp(
        detail::compose_exp(detail::compose_exp(s.R, (h * b1) * d1.xi), (h * b2) * d2.xi),
        (h * b3) * d3.xi);
    s.x += h * (b1 * d1.x + b2 * d2.x + b3 * d3.x);
  }
};

}  // namespace varp
