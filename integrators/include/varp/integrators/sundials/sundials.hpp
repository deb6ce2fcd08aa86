// SUNDIALS-backed adaptive schemes (SUNDIALS 6.4 API) on a reparametrised state of SO(3) x R^N.
// SUNDIALS integrates in R^n, so R is carried by coordinates:
//  - cvode-bdf-quat:   unit quaternion p (Hamilton, (w, x, y, z)), R = R(p / |p|),
//                      pdot = 1/2 p * (0, xi); CVODE BDF, Newton with the dense direct linear solver
//                      (difference-quotient Jacobian), and CVodeSetProjFn projecting p onto |p| = 1
//                      after every step (the error estimate is projected too).
//  - cvode-adams-expc: exponential coordinates R = R_c Exp(psi), psidot = dexp^-1(psi) xi
//                      (so3::dexp_inv, the right-Jacobian inverse); CVODE Adams with the fixed-point
//                      nonlinear solver. A root function g = |psi| - psi_max stops the integration
//                      there; the chart is re-centred (R_c <- R_c Exp(psi), psi <- 0) and CVODE is
//                      re-initialised.
//  - arkode-dp5-expc:  the same chart on ARKODE ERKStep with Dormand-Prince 5(4).
//  - arkode-v8-expc:   the same chart with Fehlberg 13-7-8 (8th order): a high-accuracy reference.
//    Two ERK details matter for accuracy (both measured, see tests/integrators/sundials_test.cpp):
//    * at a chart-switch root the crossing step is re-integrated from the last accepted state with
//      the root as stop time, so the chart is re-centred at an integrated state, not at ARKODE's
//      Hermite interpolant (degree <= 5: a 1e-8 error per run for v8 at tol 1e-13 otherwise);
//    * ERKStep 6.4 treats every table with c_s = 1 as first-same-as-last (llnl/sundials#311);
//      Fehlberg 13-7-8 is not, so it runs with one appended stage that makes the shortcut exact
//      (same method, same embedding: fsal_safe in src/sundials.cpp).
//    The Fehlberg 7(8) error estimate vanishes identically on pure quadrature components
//    (xdot = f(t) alone); the systems here are not of that kind.
//
// Contract (shared with every scheme, see concepts.hpp / registry.hpp):
//  - obs(t, x) sees t0 and the state after every accepted internal step (SUNDIALS' one-step mode),
//    every chart switch and every stop at a discontinuity; false stops the integration.
//  - The system's discontinuities (next_event) are stop times: each is hit exactly (the observer
//    sees t == the event time) and the integrator is re-initialised after it. On a segment
//    [a, b) the vector field is evaluated at t < b only (a stage at t = b is evaluated at the
//    largest double below b), so the right-continuous field after an event never leaks into the
//    last step before it.
//  - after_step(t, x) (if the system has it) runs after every accepted state, before the
//    observer; true (the vector field changed) re-initialises the integrator there.
//  - Options: rtol > 0, atol > 0 (scalars, on every coordinate; atol = 0 is rejected: psi restarts
//    at exactly 0 after every chart switch, where a pure relative error weight is undefined),
//    dt = first step (clamped to [dt_min, dt_max]; after a re-initialisation SUNDIALS estimates
//    it, except that the ERK schemes continue with their current step after a chart switch or an
//    after_step change), dt_max, dt_min (an error-test or corrector failure at |h| = dt_min is
//    fatal), psi_max in (0, pi) (checked for every SUNDIALS scheme, used by the expc ones). Bad
//    values throw std::invalid_argument naming the option (sim.rtol, sim.atol, sim.psi_max,
//    sim.dt, sim.dt_min, sim.dt_max).
//  - Every SUNDIALS error flag is thrown as IntegratorFailure with the flag's name, the time and
//    SUNDIALS' own message. A total step budget (Extras::max_steps) bounds the work of one call:
//    exceeding it is reported as CV_TOO_MUCH_WORK / ARK_TOO_MUCH_WORK. An exception thrown by the
//    system inside a SUNDIALS callback is caught there and rethrown unchanged after SUNDIALS has
//    returned. All SUNDIALS objects are owned by RAII wrappers.
//  - Stats: steps and rejected (error-test failures) are SUNDIALS' counters summed over
//    re-initialisations (steps include the step that overshot a root and was cut back);
//    rhs_evals counts every evaluation of the vector field (including CVODE's difference-quotient
//    Jacobian columns and initial-step estimates); projections counts projection calls;
//    chart_switches counts re-centrings.
//
// The compiled core (integrators/src/sundials.cpp) is type-erased: a few function pointers per
// call, negligible next to SUNDIALS' own per-step overhead.
#pragma once

#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include "varp/integrators/options.hpp"
#include "varp/integrators/concepts.hpp"
#include "varp/lie/lie_state.hpp"

namespace varp {
namespace sundials {

enum class Method { cvode_bdf_quat, cvode_adams_expc, arkode_dp5_expc, arkode_v8_expc };

/// Optional settings and diagnostics of one call.
struct Extras {
  /// Budget of internal steps over the whole call (SUNDIALS' mxstep is per call in one-step mode,
  /// so it cannot bound a run by itself). Exceeding it throws IntegratorFailure.
  std::size_t max_steps = 10'000'000;
  /// ERK schemes: on a chart-switch root, redo the crossing step from the last accepted state with
  /// the root as stop time, so that the chart is re-centred at an integrated (not an interpolated)
  /// state. ARKODE's Hermite dense output is of degree <= 5, far less accurate than the 8th-order
  /// step at tight tolerances. CVODE's dense output is of the method's order: not needed there.
  bool exact_erk_switch = true;
  /// Raw coordinates after every accepted state (quaternion (w, x, y, z) or psi, then x): n values.
  std::function<void(double t, const double* y, int n)> raw_observer;
};

namespace detail {

/// The type-erased problem the compiled core integrates.
struct Problem {
  int n = 0;           // dimension of the Euclidean part
  void* ctx = nullptr;  // the template adapter's context
  // Vector field at (R, x): xi (3) and xdot (n).
  void (*rhs)(void* ctx, double t, const Mat3& R, const double* x, double* xi, double* xdot) = nullptr;
  // Next discontinuity strictly after t (null: none).
  double (*next_event)(void* ctx, double t) = nullptr;
  // Discrete update at an accepted state (the caller's state already holds it); null: none.
  bool (*after_step)(void* ctx, double t) = nullptr;
  // Observer of an accepted state (the caller's state already holds it).
  bool (*observe)(void* ctx, double t) = nullptr;
  Mat3* R = nullptr;     // the caller's attitude: initial value in, current accepted state out
  double* x = nullptr;   // the caller's Euclidean part (n values), idem
};

/// Runs the scheme; defined in integrators/src/sundials.cpp.
IntegratorStats run(Method m, const Problem& p, double t0, double tf, const IntegratorOptions& o,
                    const Extras& extras);

}  // namespace detail

/// Scheme names, exactly as sim.integrator spells them.
inline constexpr const char* kCvodeBdfQuat = "cvode-bdf-quat";
inline constexpr const char* kCvodeAdamsExpc = "cvode-adams-expc";
inline constexpr const char* kArkodeDp5Expc = "arkode-dp5-expc";
inline constexpr const char* kArkodeV8Expc = "arkode-v8-expc";

inline const char* name(Method m) {
  switch (m) {
    case Method::cvode_bdf_quat: return kCvodeBdfQuat;
    case Method::cvode_adams_expc: return kCvodeAdamsExpc;
    case Method::arkode_dp5_expc: return kArkodeDp5Expc;
    case Method::arkode_v8_expc: return kArkodeV8Expc;
  }
  return "?";
}

/// True if `s` names a SUNDIALS scheme.
inline bool is_scheme(const std::string& s) {
  return s == kCvodeBdfQuat || s == kCvodeAdamsExpc || s == kArkodeDp5Expc || s == kArkodeV8Expc;
}

/// The method named `s`; std::invalid_argument if it is not a SUNDIALS scheme.
inline Method method_from_name(const std::string& s) {
  if (s == kCvodeBdfQuat) return Method::cvode_bdf_quat;
  if (s == kCvodeAdamsExpc) return Method::cvode_adams_expc;
  if (s == kArkodeDp5Expc) return Method::arkode_dp5_expc;
  if (s == kArkodeV8Expc) return Method::arkode_v8_expc;
  throw std::invalid_argument("not a SUNDIALS scheme: '" + s + "'");
}

/// Integrate sys from t0 to tf with SUNDIALS method m; obs(t, x) sees t0 and every accepted state.
/// Postcondition: x holds the last accepted state (tf unless the observer stopped, or the state
/// reached before an IntegratorFailure).
template <class Sys, class Obs>
  requires LieSystem<Sys>
IntegratorStats integrate(Method m, Sys& sys, typename Sys::state_type& x, double t0, double tf,
                          const IntegratorOptions& o, Obs&& obs, const Extras& extras = Extras{}) {
  using S = typename Sys::state_type;
  using D = typename Sys::deriv_type;
  using O = std::remove_reference_t<Obs>;
  constexpr int N = S::kDim;
  struct Ctx {
    Sys* sys;
    O* obs;
    S* state;
    S scratch;
    D d;
  };
  Ctx c{&sys, &obs, &x, S{}, D{}};

  detail::Problem p;
  p.n = N;
  p.ctx = &c;
  p.R = &x.R;
  p.x = x.x.data();
  p.rhs = [](void* vc, double t, const Mat3& R, const double* xs, double* xi, double* xdot) {
    Ctx& k = *static_cast<Ctx*>(vc);
    k.scratch.R = R;
    k.scratch.x = Eigen::Map<const VecN<N>>(xs);
    (*k.sys)(std::as_const(k.scratch), t, k.d);
    Eigen::Map<Vec3> xi_out(xi);
    Eigen::Map<VecN<N>> xdot_out(xdot);
    xi_out = k.d.xi;
    xdot_out = k.d.x;
  };
  if constexpr (requires(const Sys& s, double t) { s.next_event(t); })
    p.next_event = [](void* vc, double t) -> double {
      return static_cast<double>(std::as_const(*static_cast<Ctx*>(vc)->sys).next_event(t));
    };
  if constexpr (requires(Sys& s, double t, const S& st) { s.after_step(t, st); })
    p.after_step = [](void* vc, double t) -> bool {
      Ctx& k = *static_cast<Ctx*>(vc);
      return static_cast<bool>(k.sys->after_step(t, std::as_const(*k.state)));
    };
  p.observe = [](void* vc, double t) -> bool {
    Ctx& k = *static_cast<Ctx*>(vc);
    return static_cast<bool>((*k.obs)(t, std::as_const(*k.state)));
  };
  return detail::run(m, p, t0, tf, o, extras);
}

}  // namespace sundials

// Tags in the manner of the fixed-step schemes (LieEuler::name), for the registry: the name, the
// largest order the method uses and the method.
struct CvodeBdfQuat {
  static constexpr int order = 5;  // BDF orders 1-5
  static constexpr const char* name = sundials::kCvodeBdfQuat;
  static constexpr sundials::Method method = sundials::Method::cvode_bdf_quat;
};
struct CvodeAdamsExpc {
  static constexpr int order = 12;  // Adams orders 1-12
  static constexpr const char* name = sundials::kCvodeAdamsExpc;
  static constexpr sundials::Method method = sundials::Method::cvode_adams_expc;
};
struct ArkodeDp5Expc {
  static constexpr int order = 5;  // Dormand-Prince 5(4)
  static constexpr const char* name = sundials::kArkodeDp5Expc;
  static constexpr sundials::Method method = sundials::Method::arkode_dp5_expc;
};
struct ArkodeV8Expc {
  static constexpr int order = 8;  // Fehlberg 8(7)
  static constexpr const char* name = sundials::kArkodeV8Expc;
  static constexpr sundials::Method method = sundials::Method::arkode_v8_expc;
};

}  // namespace varp
