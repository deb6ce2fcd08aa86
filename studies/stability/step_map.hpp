// The linear prediction of a fixed-step scheme's largest stable step: the step h at which the
// spectral radius of the scheme's one-step map Phi_h, linearised at an equilibrium, crosses 1.
//
// Local coordinates as in linearize.hpp: around (R*, x*), delta = (dtheta, dx) with
//   retract(delta) = (R* Exp(dtheta), x* + dx),   local(R, x) = (Log(R*^T R), x - x*).
// The Jacobian of one step in these coordinates, dPhi_h, is taken by central differences:
//   column j = (local(Phi_h(retract(eps e_j))) - local(Phi_h(retract(-eps e_j)))) / (2 eps),
// and rho(h) = max |eig(dPhi_h)|. At an equilibrium of an RKMK or Lie-Euler scheme dPhi_h is the
// classical method's stability matrix R(hA) of the field's Jacobian A (the dexp^-1 and Exp
// corrections are quadratic in delta and vanish in the linearisation), so the predicted limit is
// the classical linear stability limit of the hover Jacobian's spectrum.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>

#include "varp/lie/so3.hpp"
#include "varp/sim/linearize.hpp"
#include "varp/sim/system.hpp"
#include "varp/studies/stability/stability.hpp"

namespace varp::studies {

/// One step of size h from retract(delta), returned in local coordinates: delta -> local(Phi_h).
using LocalStep = std::function<Eigen::VectorXd(const Eigen::VectorXd& delta, double h)>;

/// (R* Exp(dtheta), x* + dx) for delta = (dtheta, dx); S is a LieState<N> or a DynamicState.
template <class S>
S retract(const S& eq, const Eigen::VectorXd& delta) {
  S s = eq;
  s.R = eq.R * so3::Exp(delta.head<3>());
  s.x = eq.x + delta.tail(eq.x.size());
  return s;
}

/// (Log(R*^T R), x - x*): the inverse of retract near eq.
template <class S>
Eigen::VectorXd local_coordinates(const S& eq, const S& s) {
  Eigen::VectorXd d(3 + eq.x.size());
  d.head<3>() = so3::Log(eq.R.transpose() * s.R);
  d.tail(eq.x.size()) = s.x - eq.x;
  return d;
}

/// The step map of Stepper (a FixedStepper of concepts.hpp) on sys around eq, from t = 0.
template <class Stepper, class Sys>
LocalStep local_step(const Sys& sys, const typename Sys::state_type& eq) {
  return [sys, eq](const Eigen::VectorXd& delta, double h) {
    typename Sys::state_type s = retract(eq, delta);
    Stepper st;
    st.do_step(sys, s, 0.0, h);
    return local_coordinates(eq, s);
  };
}

/// The step map of the fixed-step scheme `scheme` on a type-erased System around eq: one step of
/// sys.integrate over [0, h] with dt = h. `sys` must outlive the result.
LocalStep system_step(const System& sys, const std::string& scheme, const DynamicState& eq);

/// dPhi_h: the n x n Jacobian of phi(., h) at delta = 0 by central differences of step eps.
Eigen::MatrixXd step_jacobian(const LocalStep& phi, int n, double h, double eps = kJacobianStep);

/// max |lambda| over the eigenvalues of M.
double spectral_radius(const Eigen::MatrixXd& M);

/// Where rho(h) crosses 1: the search of bracket_max_dt (from dt0, doubled while rho < 1 up to the
/// cap, or halved while rho >= 1, then bisected to rel) with "rho(h) < 1" as the pass criterion.
/// `stable` is the largest step found with rho < 1 (rho_stable its radius), `unstable` the smallest
/// step above it with rho >= 1. Without a crossing, `stable` or `unstable` is empty and `note` says
/// why: rho < 1 up to the cap (no linear limit in the range searched), or rho >= 1 down to the
/// smallest step tried (the linearisation itself is unstable, or every step tried is too large).
/// The search assumes a single crossing: a narrow unstable window skipped by a doubling is missed.
struct StepPrediction {
  std::optional<double> stable, unstable;
  std::optional<double> rho_stable;
  std::string note;
  /// The predicted largest stable step: `stable`, when a crossing was bracketed.
  std::optional<double> max_dt() const { return unstable ? stable : std::nullopt; }
};
StepPrediction predict_max_dt(const StepSearch& s, const std::function<double(double)>& rho);

/// predict_max_dt for `scheme` on the closed loop of cfg linearised at its hover point
/// (hover_config, System::hover_state, hover_layout's coordinates).
StepPrediction predict_hover_max_dt(const Config& cfg, const std::string& scheme, const StepSearch& s);

}  // namespace varp::studies
