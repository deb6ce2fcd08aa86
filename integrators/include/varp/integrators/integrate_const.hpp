// Fixed-step driver. Time is t = a + i h on each smooth segment [a, b] between consecutive
// discontinuities (the system's next_event), never accumulated; with events on the grid
// t0 + n dt (the catalog's case) the steps are exactly dt. Each segment takes
// n = ceil((b - a) / dt) equal steps h = (b - a) / n <= dt, so every event is stepped onto exactly.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "varp/integrators/concepts.hpp"

namespace varp {

struct IntegrateResult {
  std::size_t steps = 0;   // accepted steps
  double t_end = 0.0;      // time of the last state
  bool stopped = false;    // the observer asked to stop
};

/// Number of equal steps of at most dt that cover a span (robust to a span that is a multiple of
/// dt up to round-off). Throws std::overflow_error when that number does not fit a std::size_t
/// (or is not a number): converting such a double to an integer is undefined behaviour.
inline std::size_t steps_for_span(double span, double dt) {
  static_assert(sizeof(std::size_t) == 8, "the limit below is 2^64");
  const double n = std::ceil(span / dt * (1.0 - 1e-12));
  if (!(n < 0x1p64)) {  // 2^64 is exact as a double; every double below it converts (NaN fails)
    std::ostringstream msg;
    msg << "steps_for_span: a span of " << span << " s in steps of at most " << dt << " s takes " << n
        << " steps, more than a size_t holds";
    throw std::overflow_error(msg.str());
  }
  return static_cast<std::size_t>(std::max(1.0, n));
}

/// Integrate from t0 to tf with steps of at most dt; obs(t, x) sees t0 and every accepted step.
/// Preconditions: dt > 0 finite, tf >= t0. Postcondition: x is the state at tf unless the observer
/// stopped earlier (then at result.t_end).
template <class Stepper, class Sys, class Observer = NullObserver>
  requires FixedStepper<Stepper, Sys>
IntegrateResult integrate_const(Stepper& stepper, Sys& sys, typename Sys::state_type& x, double t0,
                                double tf, double dt, Observer&& obs = Observer{}) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("integrate_const: dt must be positive and finite");
  if (!(tf >= t0)) throw std::invalid_argument("integrate_const: tf must not precede t0");
  IntegrateResult res;
  res.t_end = t0;
  if (!obs(t0, std::as_const(x))) {
    res.stopped = true;
    return res;
  }
  double a = t0;
  while (a < tf) {
    double b = tf;
    if constexpr (requires { sys.next_event(a); }) b = std::min(tf, sys.next_event(a));
    const std::size_t n = steps_for_span(b - a, dt);
    const double h = (b - a) / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double t = a + static_cast<double>(i) * h;
      const double t_next = (i + 1 == n) ? b : a + static_cast<double>(i + 1) * h;
      stepper.do_step(sys, x, t, t_next - t);
      ++res.steps;
      res.t_end = t_next;
      bool changed = false;
      if constexpr (requires { sys.after_step(t_next, x); }) changed = sys.after_step(t_next, x);
      (void)changed;
      if (!obs(t_next, std::as_const(x))) {
        res.stopped = true;
        return res;
      }
    }
    a = b;
  }
  return res;
}

}  // namespace varp
