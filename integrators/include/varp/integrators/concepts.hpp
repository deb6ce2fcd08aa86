// Concepts of the integrator layer, in the manner of odeint: a System evaluates the vector field,
// a Stepper advances a state by one step, an Observer sees each accepted state, and a free-function
// drivers (integrate_const.hpp, integrate_adaptive.hpp) ties them together.
//
// System (on SO(3) x R^N):
//   using state_type = LieState<N>; using deriv_type = LieTangent<N>;
//   void operator()(const state_type& x, double t, deriv_type& d) const;   // R^T Rdot = [[d.xi]]
//   optional: double next_event(double t) const;   // next discontinuity strictly after t
//   optional: bool after_step(double t, const state_type& x);  // discrete update; true if the
//                                                                 // vector field changed
// Fixed-step stepper:
//   static constexpr int order;   // nominal order of convergence
//   static constexpr int stages;  // right-hand-side evaluations per step
//   template <class Sys> void do_step(const Sys&, state_type& x, double t, double h);
//   Precondition: the vector field is smooth on [t, t + h). Discontinuities are right-continuous
//   (impulses, timed targets take their new value at the event time) and drivers step exactly
//   onto them, so a stage at t + h of a step that ends on an event must be evaluated just below
//   next_event(t) (the Lie-group steppers clamp their stage times). Postcondition: x holds the state at
//   t + h; a Lie stepper keeps x.R on SO(3) to round-off (it updates R only through Exp).
// Observer: bool operator()(double t, const state_type& x); false stops the integration.
#pragma once

#include <concepts>

#include "varp/integrators/options.hpp"
#include "varp/lie/lie_state.hpp"

namespace varp {

template <class S>
concept LieSystem = requires(const S& sys, const typename S::state_type& x, double t,
                             typename S::deriv_type& d) {
  { sys(x, t, d) };
};

template <class St, class Sys>
concept FixedStepper = LieSystem<Sys> && requires(St& st, const Sys& sys,
                                                  typename Sys::state_type& x, double t, double h) {
  { st.do_step(sys, x, t, h) };
  { St::order } -> std::convertible_to<int>;
  { St::stages } -> std::convertible_to<int>;
};

/// Adaptive stepper concept: one attempted step with an error estimate.
template <class St, class Sys>
concept AdaptiveStepper = LieSystem<Sys> &&
    requires(const St& st, const Sys& sys, const typename Sys::state_type& x0,
             const typename Sys::deriv_type& f0, double t, double h, double t_event,
             const IntegratorOptions& o, typename Sys::state_type& x1,
             typename Sys::deriv_type& f1) {
  { st.try_step(sys, x0, f0, t, h, t_event, o, x1, f1) } -> std::convertible_to<double>;
  { St::order } -> std::convertible_to<int>;
  { St::error_order } -> std::convertible_to<int>;
  { St::new_evals_per_step } -> std::convertible_to<int>;
};

/// The default observer: sees nothing, never stops.
struct NullObserver {
  template <class X>
  bool operator()(double, const X&) const noexcept {
    return true;
  }
};

}  // namespace varp
