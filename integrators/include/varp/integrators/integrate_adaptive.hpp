// Adaptive driver: an AdaptiveStepper (concepts.hpp; e.g. steppers/dormand_prince.hpp) under a
// PiStepController (step_controller.hpp), onto every event of the system exactly.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "varp/integrators/concepts.hpp"
#include "varp/integrators/options.hpp"
#include "varp/integrators/step_controller.hpp"

namespace varp {

namespace detail {
inline std::string fmt_num(double x, int digits = 9) {
  std::ostringstream os;
  os.precision(digits);
  os << x;
  return os.str();
}

/// Refuse options an adaptive scheme cannot run with (std::invalid_argument naming the scheme).
inline void check_adaptive_options(const std::string& who, const IntegratorOptions& o, double t0, double tf) {
  if (!(o.dt > 0.0) || !std::isfinite(o.dt))
    throw std::invalid_argument(who + "dt (initial step) must be positive and finite");
  if (!(o.dt_max > 0.0)) throw std::invalid_argument(who + "dt_max must be positive");
  if (!(o.dt_min >= 0.0) || !(o.dt_min <= o.dt_max))
    throw std::invalid_argument(who + "need 0 <= dt_min <= dt_max");
  if (!(o.rtol >= 0.0) || !(o.atol >= 0.0) || !(o.rtol + o.atol > 0.0))
    throw std::invalid_argument(who + "tolerances must be non-negative and not both zero");
  if (!(tf >= t0)) throw std::invalid_argument(who + "tf must not precede t0");
}

/// The controller asks for a step below dt_min (or below the resolution of t): give up, saying
/// when and why, rather than creep (or hang) towards a singularity.
[[noreturn]] inline void fail_step(const std::string& who, const IntegratorOptions& o, double h_next,
                                   double h_last, double err, double t_at, const char* what) {
  throw IntegratorFailure(who + "step size " + fmt_num(h_next, 3) + " s below dt_min = " + fmt_num(o.dt_min, 3) +
                              " s at t = " + fmt_num(t_at) + " s: the last step (h = " + fmt_num(h_last, 3) +
                              " s) was " + what + " " + fmt_num(err, 3) + " (rtol = " + fmt_num(o.rtol, 3) +
                              ", atol = " + fmt_num(o.atol, 3) +
                              "); the tolerance is too tight for dt_min, or the solution is "
                              "singular or non-smooth there",
                          t_at);
}

/// The next discontinuity of sys after t (+inf without events); a broken contract is a failure.
template <class Sys>
double next_event_after(const Sys& sys, double t, const std::string& who) {
  double ev = std::numeric_limits<double>::infinity();
  if constexpr (requires { sys.next_event(t); }) ev = sys.next_event(t);
  if (!(ev > t))
    throw IntegratorFailure(
        who + "next_event(" + fmt_num(t) + ") = " + fmt_num(ev) + " does not lie after t (broken system contract)", t);
  return ev;
}
}  // namespace detail

/// Adaptive driver. Integrates sys from t0 to tf with error control per step (options: rtol, atol,
/// dt = initial step, dt_max, dt_min). Every event time sys.next_event(t) in (t0, tf) and tf itself
/// are stepped onto exactly (the last step of a segment is clipped to land on it, t_next = the
/// event time bit for bit). After each accepted step sys.after_step(t, x) (if present) runs; when
/// it returns true, or after an event, the FSAL value and the controller history are discarded (the
/// field changed). obs(t, x) sees t0 and every accepted step; false stops. Throws
/// std::invalid_argument for invalid options, IntegratorFailure when the error test would need a
/// step below dt_min (or below the resolution of t), with a message saying when and why.
template <class Stepper, class Sys, class Observer = NullObserver>
  requires AdaptiveStepper<Stepper, Sys>
IntegratorStats integrate_adaptive(const Stepper& stepper, Sys& sys, typename Sys::state_type& x,
                                   double t0, double tf, const IntegratorOptions& o,
                                   Observer&& obs = Observer{}) {
  const std::string who = std::string(Stepper::name) + ": ";
  detail::check_adaptive_options(who, o, t0, tf);
  IntegratorStats st;
  st.t_end = t0;
  if (!obs(t0, std::as_const(x))) {
    st.stopped = true;
    return st;
  }
  PiStepController ctl(Stepper::error_order, o.dt_max);
  double t = t0, h = std::min(o.dt, o.dt_max);
  bool have_f0 = false;
  typename Sys::deriv_type f0, f1;
  typename Sys::state_type x1;
  while (t < tf) {
    const double ev = detail::next_event_after(sys, t, who);
    const double b = std::min(tf, ev);
    if (!have_f0) {
      sys(x, t, f0);
      ++st.rhs_evals;
      have_f0 = true;
    }
    for (;;) {  // attempts until one is accepted (or the step falls below dt_min)
      const bool clipped = !(t + h < b);
      const double t_next = clipped ? b : t + h;
      const double hs = t_next - t;
      const double err = stepper.try_step(sys, x, f0, t, hs, ev, o, x1, f1);
      st.rhs_evals += static_cast<std::size_t>(Stepper::new_evals_per_step);
      if (!(err <= 1.0)) {
        ++st.rejected;
        h = ctl.rejected(hs, err);
        if (h < o.dt_min || !(t + h > t)) detail::fail_step(who, o, h, hs, err, t, "the error test failed with scaled error");
        continue;
      }
      h = ctl.accepted(hs, h, err, clipped);
      x = x1;
      t = t_next;
      ++st.steps;
      st.t_end = t;
      bool changed = t == ev;  // f1 was evaluated at the left limit; the field beyond differs
      if (!changed) f0 = f1;
      if constexpr (requires { sys.after_step(t, x); }) changed = sys.after_step(t, std::as_const(x)) || changed;
      if (changed) {
        have_f0 = false;
        ctl.reset_history();
      }
      if (!obs(t, std::as_const(x))) {
        st.stopped = true;
        return st;
      }
      if (t < tf && (h < o.dt_min || !(t + h > t))) detail::fail_step(who, o, h, hs, err, t, "accepted with scaled error");
      break;
    }
  }
  return st;
}

}  // namespace varp
