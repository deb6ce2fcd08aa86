// Every scheme by name (sim.integrator), behind one free function run_scheme(). Each scheme is a
// compile-time type, so nothing virtual or std::function sits inside a step.
// To add a scheme: include its header, add its name to scheme_names() and a branch to run_scheme().
#pragma once

#include <string>
#include <vector>

#include "varp/integrators/integrate.hpp"
#include "varp/integrators/lie_euler.hpp"
#include "varp/integrators/cg3.hpp"     // [fixed-step Lie-group schemes]
#include "varp/integrators/rkmk.hpp"    // [fixed-step Lie-group schemes]
#include "varp/integrators/rkmk45.hpp"  // [adaptive Lie-group schemes]
#include "varp/integrators/options.hpp"
#include "varp/integrators/stepper.hpp"
#include "varp/integrators/sundials.hpp"  // [SUNDIALS schemes]

namespace varp {

inline const std::vector<std::string>& scheme_names() {
  static const std::vector<std::string> names{
      LieEuler::name, EulerEmbedded::name,
      // [fixed-step Lie-group schemes]
      Rkmk2::name, Rkmk4::name, Cg3::name, Rkmk5Fixed::name,
      Rkmk4BadWeights::name,  // negative control (order 2), see rkmk.hpp
      // [adaptive Lie-group schemes]
      Rkmk45::name,
      // [SUNDIALS schemes]
      CvodeBdfQuat::name, CvodeAdamsExpc::name, ArkodeDp5Expc::name, ArkodeV8Expc::name,
  };
  return names;
}

namespace detail {
template <class Stepper, class Sys, class Obs>
IntegratorStats run_fixed(Sys& sys, typename Sys::state_type& x, double t0, double tf,
                          const IntegratorOptions& o, Obs&& obs) {
  Stepper st;
  const IntegrateResult r = integrate_const(st, sys, x, t0, tf, o.dt, std::forward<Obs>(obs));
  IntegratorStats s;
  s.steps = r.steps;
  s.rhs_evals = r.steps * static_cast<std::size_t>(Stepper::stages);
  s.t_end = r.t_end;
  s.stopped = r.stopped;
  return s;
}
}  // namespace detail

/// Integrate sys from t0 to tf with the scheme `name`; obs(t, x) sees every accepted state.
/// Throws std::invalid_argument for an unknown name (the caller turns it into an option error),
/// IntegratorFailure when the scheme cannot continue.
template <class Sys, class Obs>
IntegratorStats run_scheme(const std::string& name, Sys& sys, typename Sys::state_type& x,
                           double t0, double tf, const IntegratorOptions& o, Obs&& obs) {
  if (name == LieEuler::name) return detail::run_fixed<LieEuler>(sys, x, t0, tf, o, std::forward<Obs>(obs));
  if (name == EulerEmbedded::name)
    return detail::run_fixed<EulerEmbedded>(sys, x, t0, tf, o, std::forward<Obs>(obs));
  // [fixed-step Lie-group schemes: branches]
  if (name == Rkmk2::name) return detail::run_fixed<Rkmk2>(sys, x, t0, tf, o, std::forward<Obs>(obs));
  if (name == Rkmk4::name) return detail::run_fixed<Rkmk4>(sys, x, t0, tf, o, std::forward<Obs>(obs));
  if (name == Cg3::name) return detail::run_fixed<Cg3>(sys, x, t0, tf, o, std::forward<Obs>(obs));
  if (name == Rkmk5Fixed::name)
    return detail::run_fixed<Rkmk5Fixed>(sys, x, t0, tf, o, std::forward<Obs>(obs));
  if (name == Rkmk4BadWeights::name)
    return detail::run_fixed<Rkmk4BadWeights>(sys, x, t0, tf, o, std::forward<Obs>(obs));
  // [adaptive Lie-group schemes: branches]
  if (name == Rkmk45::name) return integrate_adaptive(Rkmk45{}, sys, x, t0, tf, o, std::forward<Obs>(obs));
  // [SUNDIALS schemes: branches]
  if (sundials::is_scheme(name))
    return sundials::integrate(sundials::method_from_name(name), sys, x, t0, tf, o, std::forward<Obs>(obs));
  std::string valid;
  for (const auto& n : scheme_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown integrator '" + name + "' (valid: " + valid + ")");
}

/// What a scheme is: its nominal order (for variable-order SUNDIALS methods, the largest order the
/// method uses; for the negative control rkmk4-bad-weights, the order its structure claims) and whether it chooses its own steps (then studies sweep tolerances, not steps).
struct SchemeInfo {
  int order = 0;
  bool adaptive = false;
  bool negative_control = false;  // a deliberately flawed scheme (studies leave it out by default)
};

/// Throws std::invalid_argument for an unknown name.
inline SchemeInfo scheme_info(const std::string& name) {
  struct Row {
    const char* name;
    SchemeInfo info;
  };
  static const Row rows[] = {
      {"lie-euler", {1, false}},       {"euler-embedded", {1, false}}, {"rkmk2", {2, false}},
      {"cg3", {3, false}},             {"rkmk4", {4, false}},          {"rkmk45", {5, true}},
      {"rkmk5-fixed", {5, false}},     {"rkmk4-bad-weights", {4, false, true}},
      {"cvode-bdf-quat", {5, true}},   {"cvode-adams-expc", {12, true}},
      {"arkode-dp5-expc", {5, true}},  {"arkode-v8-expc", {8, true}},
  };
  for (const auto& r : rows)
    if (name == r.name) return r.info;
  throw std::invalid_argument("unknown integrator '" + name + "'");
}

/// The schemes a study uses when none are named: every scheme but the negative controls.
inline const std::vector<std::string>& default_study_schemes() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& n : scheme_names())
      if (!scheme_info(n).negative_control) v.push_back(n);
    return v;
  }();
  return names;
}

}  // namespace varp
