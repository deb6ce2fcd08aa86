// The finite-difference Jacobian of a system on SO(3) x R^N in the local coordinates of
// linearize.hpp, as templates over the loop type: included where a loop type is known
// (system_model.hpp, tests of one loop), not by the users of a System.
#pragma once

#include <Eigen/Core>

#include "varp/lie/so3.hpp"
#include "varp/sim/linearize.hpp"

namespace varp {

/// The field of `sys` at time t in local coordinates delta = (dtheta, dx) around `eq`:
/// F(delta) = (dexp^-1(dtheta) xi, xdot) evaluated at R = R_eq Exp(dtheta), x = x_eq + dx.
template <class Sys>
Eigen::VectorXd local_field(const Sys& sys, const typename Sys::state_type& eq, double t,
                            const Eigen::VectorXd& delta) {
  constexpr int N = Sys::state_type::kDim;
  typename Sys::state_type s = eq;
  const Vec3 dtheta = delta.head<3>();
  s.R = eq.R * so3::Exp(dtheta);
  s.x = eq.x + delta.tail<N>();
  typename Sys::deriv_type d;
  sys(s, t, d);
  Eigen::VectorXd F(3 + N);
  F.head<3>() = so3::dexp_inv(dtheta, d.xi);
  F.tail<N>() = d.x;
  return F;
}

/// Jacobian (3+N) x (3+N) of local_field at delta = 0, by central differences of step h.
/// `sys` is any System of the concepts.hpp contract (only operator() is used: a discrete update or
/// an event of the system does not enter the linearisation). Precondition: eq is an equilibrium
/// (or the result is the Jacobian of the field there, in the same coordinates).
template <class Sys>
Eigen::MatrixXd lie_jacobian(const Sys& sys, const typename Sys::state_type& eq, double t = 0.0,
                             double h = kJacobianStep) {
  constexpr int n = 3 + Sys::state_type::kDim;
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    d[j] = h;
    const Eigen::VectorXd fp = local_field(sys, eq, t, d);
    d[j] = -h;
    const Eigen::VectorXd fm = local_field(sys, eq, t, d);
    d[j] = 0.0;
    A.col(j) = (fp - fm) / (2.0 * h);
  }
  return A;
}

}  // namespace varp
