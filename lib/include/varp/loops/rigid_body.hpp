// Torque-free rigid body on SO(3) x R^3 (x = W_B, body angular velocity): the cheap, exactly
// solvable test system of the integrator layer.
//   Rdot = R [[W]],   J Wdot = (J W) x W   (Euler's equations without torque).
// Invariants: kinetic energy 1/2 W^T J W, body |J W|, spatial angular momentum R J W.
// For an axisymmetric body (Jx = Jy = I1, Jz = I3) the flow has the closed form of docs/model.md
// ("A closed form for verifying integrators"): with P0 = J W0, c = P0_z (1/I3 - 1/I1),
//   R(t) = R0 Exp(t P0 / I1) Exp(t c e_z),   W(t) = J^-1 Exp(-t c e_z) P0.
// (Derivation: Pdot = P x W = -c e_z x P, so P(t) = Exp(-t c e_z) P0; then
// R^T Rdot = Exp(-t c e_z) [[P0]] Exp(t c e_z) / I1 + c [[e_z]] = [[P / I1 + c e_z]] = [[J^-1 P]].)
#pragma once

#include <stdexcept>

#include "varp/lie/so3.hpp"
#include "varp/model/quadcopter_state.hpp"

namespace varp {

struct RigidBody {
  Vec3 J = Vec3(7.5e-3, 7.5e-3, 1.3e-2);  // principal inertia (kg m^2); default: OS4, Table 1

  using state_type = LieState<3>;
  using deriv_type = LieTangent<3>;

  void operator()(const state_type& s, double /*t*/, deriv_type& d) const {
    d.xi = s.x;
    d.x = J.cwiseProduct(s.x).cross(s.x).cwiseQuotient(J);
  }

  double energy(const state_type& s) const { return 0.5 * s.x.dot(J.cwiseProduct(s.x)); }
  Vec3 spatial_momentum(const state_type& s) const { return s.R * J.cwiseProduct(s.x); }
};

/// Exact state at time t (from s0 at time 0) of the torque-free axisymmetric body.
/// Precondition: J.x() == J.y() (symmetry about the body z axis); throws std::invalid_argument
/// otherwise.
inline LieState<3> rigid_body_axisymmetric(const Vec3& J, const LieState<3>& s0, double t) {
  if (J.x() != J.y()) throw std::invalid_argument("rigid_body_axisymmetric: needs Jx == Jy");
  const double I1 = J.x(), I3 = J.z();
  const Vec3 P0 = J.cwiseProduct(s0.x);
  const double c = P0.z() * (1.0 / I3 - 1.0 / I1);
  LieState<3> s;
  s.R = s0.R * so3::Exp((t / I1) * P0) * so3::Exp(Vec3(0.0, 0.0, t * c));
  s.x = (so3::Exp(Vec3(0.0, 0.0, -t * c)) * P0).cwiseQuotient(J);
  return s;
}

}  // namespace varp
