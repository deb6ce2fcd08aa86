// Adaptive RKMK on the embedded Dormand-Prince 5(4) pair ("rkmk45"), its fixed-step 5th-order
// member ("rkmk5-fixed", for convergence tests) and the adaptive driver integrate_adaptive().
//
// Tableau: J. R. Dormand & P. J. Prince, "A family of embedded Runge-Kutta formulae", J. Comput.
// Appl. Math. 6 (1980) 19-26 (the DOPRI5 of Hairer, Norsett & Wanner, Solving ODE I, Sec. II.5,
// Table 5.2). 7 stages, FSAL: the 7th stage is the field at the 5th-order solution, so an accepted
// step costs 6 new evaluations. The RKMK construction is that of rkmk.hpp (psi-ODE with the exact
// dexp^-1), so both members keep their classical orders on SO(3) x R^N.
//
// Error estimate, in the algebra: the difference of the two updates,
//   e_psi = h sum_i (b_i - bhat_i) k_i in so(3) = R^3,   e_x = h sum_i (b_i - bhat_i) l_i in R^N,
// measured in the RMS norm (Hairer-Norsett-Wanner I, eq. II.4.11)
//   err = sqrt( (sum_j (e_psi_j / sc_R)^2 + sum_j (e_x_j / sc_j)^2) / (3 + N) ),
//   sc_R = atol + rtol * 1 rad (an attitude has no magnitude to be relative to; R has unit-size
//   entries, so one radian is the natural reference),  sc_j = atol + rtol * max(|x0_j|, |x1_j|).
// A step is accepted when err <= 1.
//
// Step-size control (Hairer-Norsett-Wanner I, Sec. II.4 and the PI controller of DOPRI5, after
// Gustafsson): h_new = h * clamp(0.9 err^-(1/5 - 0.75 beta) err_prev^beta, 0.2, 5), beta = 0.04,
// err_prev the error of the last accepted step (floored at 1e-4); after a rejection
// h_new = h * clamp(0.9 err^-1/5, 0.2, 1) and no growth on the next accepted step. A non-finite
// error (a stage left the domain of the field) counts as a rejection with the factor 0.2.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "varp/integrators/options.hpp"
#include "varp/integrators/rkmk.hpp"
#include "varp/integrators/stepper.hpp"

namespace varp {

/// The Dormand-Prince coefficients; row 7 of a equals b (FSAL).
struct DormandPrince {
  static constexpr std::array<std::array<double, 7>, 7> a{{
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0},
      {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0, 0.0},
      {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0, 0.0},
      {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0},
  }};
  static constexpr std::array<double, 7> c{0.0,       1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0,
                                           8.0 / 9.0, 1.0,       1.0};
  // 5th-order weights (= row 7 of a) and the embedded 4th-order weights.
  static constexpr std::array<double, 7> b{
      35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0};
  static constexpr std::array<double, 7> bhat{
      5179.0 / 57600.0, 0.0,       7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0,
      187.0 / 2100.0,   1.0 / 40.0};
  // Error weights b - bhat (the 5th-order minus the 4th-order update, per unit h).
  static constexpr std::array<double, 7> e = [] {
    std::array<double, 7> r{};
    for (std::size_t i = 0; i < 7; ++i) r[i] = b[i] - bhat[i];
    return r;
  }();
};

/// The full 7-stage tableau for detail::rkmk_stages (the adaptive stepper).
struct Dp45Tableau : DormandPrince {
  static constexpr int stages = 7;
};

/// The 5th-order member alone (stages 1-6 and b): a fixed-step order-5 RKMK, used to measure the
/// order of the pair's propagated solution and as a reference integrator in tests.
struct Dp5Tableau {
  static constexpr const char* name = "rkmk5-fixed";
  static constexpr int order = 5;
  static constexpr int stages = 6;
  static constexpr std::array<std::array<double, 6>, 6> a = [] {
    std::array<std::array<double, 6>, 6> r{};
    for (std::size_t i = 0; i < 6; ++i)
      for (std::size_t j = 0; j < 6; ++j) r[i][j] = DormandPrince::a[i][j];
    return r;
  }();
  static constexpr std::array<double, 6> b = [] {
    std::array<double, 6> r{};
    for (std::size_t i = 0; i < 6; ++i) r[i] = DormandPrince::b[i];  // b_7 = 0
    return r;
  }();
  static constexpr std::array<double, 6> c = [] {
    std::array<double, 6> r{};
    for (std::size_t i = 0; i < 6; ++i) r[i] = DormandPrince::c[i];
    return r;
  }();
};
using Rkmk5Fixed = Rkmk<Dp5Tableau>;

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

/// RKMK Dormand-Prince 5(4).
/// Contract of try_step(sys, x0, f0, t, h, t_event, opts, x1, f1): f0 is the field at (x0, t)
/// (FSAL from the previous step, or a fresh evaluation); t_event is the next discontinuity
/// (+inf if none), h > 0 with t + h <= t_event. Stage times are clamped below t_event (rkmk.hpp),
/// so the field must be smooth on (t, t + h). Returns the scaled RMS error (accept if <= 1) and
/// writes x1 (the 5th-order solution at t + h, R updated by Exp only: on SO(3) to round-off) and
/// f1, the field at (x1, t + h) -- or at the left-limit time just below t_event when t + h reaches
/// it, in which case f1 must not be reused across the event. Makes 6 field evaluations; no
/// allocation.
struct Rkmk45 {
  static constexpr const char* name = "rkmk45";
  static constexpr int order = 5;
  static constexpr int error_order = 4;
  static constexpr int stages = 7;
  static constexpr int new_evals_per_step = 6;  // FSAL

  template <class Sys>
  double try_step(const Sys& sys, const typename Sys::state_type& x0,
                  const typename Sys::deriv_type& f0, double t, double h, double t_event,
                  const IntegratorOptions& o, typename Sys::state_type& x1,
                  typename Sys::deriv_type& f1) const {
    using X = detail::euclid_t<Sys>;
    constexpr int S = Dp45Tableau::stages;
    std::array<Vec3, S> k;
    std::array<X, S> l;
    detail::rkmk_stages<Dp45Tableau>(sys, x0, f0, t, h,
                                     detail::stage_time_limit_from_event(t_event), k, l, x1, f1);
    // Stage 7 sits at psi_7 = h sum_j b_j k_j: x1 (the state of stage 7) is the 5th-order update.
    const Vec3 e_psi = h * detail::weighted_sum<DormandPrince::e>(k, std::make_index_sequence<S>{});
    const X e_x = h * detail::weighted_sum<DormandPrince::e>(l, std::make_index_sequence<S>{});
    const double scR = o.atol + o.rtol;
    double sum = (e_psi / scR).squaredNorm();
    for (int j = 0; j < X::RowsAtCompileTime; ++j) {
      const double sc = o.atol + o.rtol * std::max(std::abs(x0.x[j]), std::abs(x1.x[j]));
      const double r = e_x[j] / sc;
      sum += r * r;
    }
    return std::sqrt(sum / static_cast<double>(3 + X::RowsAtCompileTime));
  }
};

namespace detail {
inline std::string fmt_num(double x, int digits = 9) {
  std::ostringstream os;
  os.precision(digits);
  os << x;
  return os.str();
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
  constexpr double inf = std::numeric_limits<double>::infinity();
  constexpr double safety = 0.9, fac_min = 0.2, fac_max = 5.0, beta = 0.04;
  constexpr double expo = 1.0 / (Stepper::error_order + 1) - 0.75 * beta;
  const std::string who = std::string(Stepper::name) + ": ";
  if (!(o.dt > 0.0) || !std::isfinite(o.dt))
    throw std::invalid_argument(who + "dt (initial step) must be positive and finite");
  if (!(o.dt_max > 0.0)) throw std::invalid_argument(who + "dt_max must be positive");
  if (!(o.dt_min >= 0.0) || !(o.dt_min <= o.dt_max))
    throw std::invalid_argument(who + "need 0 <= dt_min <= dt_max");
  if (!(o.rtol >= 0.0) || !(o.atol >= 0.0) || !(o.rtol + o.atol > 0.0))
    throw std::invalid_argument(who + "tolerances must be non-negative and not both zero");
  if (!(tf >= t0)) throw std::invalid_argument(who + "tf must not precede t0");

  IntegratorStats st;
  st.t_end = t0;
  if (!obs(t0, std::as_const(x))) {
    st.stopped = true;
    return st;
  }
  double t = t0;
  double h = std::min(o.dt, o.dt_max);
  double err_prev = 1e-4;
  bool last_rejected = false, have_f0 = false;
  typename Sys::deriv_type f0, f1;
  typename Sys::state_type x1;
  // The controller asks for a step below dt_min (or below the resolution of t): give up, saying
  // when and why, rather than creep (or hang) towards a singularity.
  auto fail = [&](double h_next, double h_last, double err, double t_at, const char* what) {
    throw IntegratorFailure(who + "step size " + detail::fmt_num(h_next, 3) +
                                " s below dt_min = " + detail::fmt_num(o.dt_min, 3) +
                                " s at t = " + detail::fmt_num(t_at) + " s: the last step (h = " +
                                detail::fmt_num(h_last, 3) + " s) was " + what + " " +
                                detail::fmt_num(err, 3) + " (rtol = " + detail::fmt_num(o.rtol, 3) +
                                ", atol = " + detail::fmt_num(o.atol, 3) +
                                "); the tolerance is too tight for dt_min, or the solution is "
                                "singular or non-smooth there",
                            t_at);
  };
  while (t < tf) {
    double ev = inf;
    if constexpr (requires { sys.next_event(t); }) ev = sys.next_event(t);
    if (!(ev > t))
      throw IntegratorFailure(who + "next_event(" + detail::fmt_num(t) +
                                  ") = " + detail::fmt_num(ev) +
                                  " does not lie after t (broken system contract)",
                              t);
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
      if (err <= 1.0) {
        double fac = err > 0.0 ? safety * std::pow(err, -expo) * std::pow(err_prev, beta) : fac_max;
        fac = std::clamp(fac, fac_min, last_rejected ? 1.0 : fac_max);
        double h_new = hs * fac;
        if (clipped) h_new = std::max(h_new, h);  // a clipped step says nothing against h
        h = std::min(h_new, o.dt_max);
        err_prev = std::max(err, 1e-4);
        last_rejected = false;
        x = x1;
        t = t_next;
        ++st.steps;
        st.t_end = t;
        if (t == ev) {
          // f1 was evaluated at the left limit; the field beyond the event differs.
          have_f0 = false;
          err_prev = 1e-4;
        } else {
          f0 = f1;
        }
        bool changed = false;
        if constexpr (requires { sys.after_step(t, x); })
          changed = sys.after_step(t, std::as_const(x));
        if (changed) {
          have_f0 = false;
          err_prev = 1e-4;
        }
        if (!obs(t, std::as_const(x))) {
          st.stopped = true;
          return st;
        }
        if (t < tf && (h < o.dt_min || !(t + h > t)))
          fail(h, hs, err, t, "accepted with scaled error");
        break;
      }
      ++st.rejected;
      const double fac =
          std::isfinite(err)
              ? std::clamp(safety * std::pow(err, -1.0 / (Stepper::error_order + 1)), fac_min, 1.0)
              : fac_min;
      h = hs * fac;
      last_rejected = true;
      if (h < o.dt_min || !(t + h > t))
        fail(h, hs, err, t, "the error test failed with scaled error");
    }
  }
  return st;
}

}  // namespace varp
