// The flight's system for a configuration: the control law (controller.law, with the controller's
// model parameters model.*) closed by the plant (controller.plant), as a concrete type of
// lib/include/varp/plant_loop.hpp. One type per (law, plant, motors):
//
//   law \ plant          ideal                      rotors, motor_tau = 0      rotors, motor_tau > 0
//   double-varp(-damped) IdealLoop<VarpLaw>         RotorLoop<VarpLaw, false>   RotorLoop<VarpLaw, true>
//   so3-varp-full        IdealLoop<So3VarpFullLaw>  RotorLoop<..., false>       RotorLoop<..., true>
//   geometric-se3        IdealLoop<GeometricSe3Law> RotorLoop<..., false>       RotorLoop<..., true>
//
// State dimensions N (LieState<N>): 9 (+6 so3-varp-full's reference system) (+4 motors).
// Studies that need the system itself (linearisation, custom integration) use visit_system:
//
//   const Eigen::MatrixXd A = visit_system(cfg, [&](auto& sys, const auto& x0) {
//     auto eq = x0;               // sys's state_type, e.g. LieState<13>
//     ...                         // set the equilibrium (hover_state below)
//     return lie_jacobian(sys, eq);
//   });
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

#include "varp/sim/config.hpp"
#include "varp/sim/flight.hpp"
#include "varp/control/varp_law.hpp"
#include "varp/control/so3_varp_full_law.hpp"
#include "varp/control/geometric_se3_law.hpp"
#include "varp/loops/ideal_loop.hpp"
#include "varp/loops/rotor_loop.hpp"

namespace varp {

/// The laws of cfg, with the controller's model parameters.
inline VarpLaw make_varp_law(const Config& cfg) {
  VarpLaw l;
  l.model = model_vehicle(cfg.vehicle, cfg.model);
  l.gains = cfg.gains;
  l.tau2_frame = cfg.controller.tau2_frame;
  l.kv = cfg.controller.law == "double-varp-damped" ? cfg.gains.kv : 0.0;
  return l;
}
inline So3VarpFullLaw make_so3_full_law(const Config& cfg) {
  So3VarpFullLaw l;
  l.model = model_vehicle(cfg.vehicle, cfg.model);
  l.gains = cfg.gains;
  l.tau2_frame = cfg.controller.tau2_frame;
  l.kappa = cfg.gains.kappa;
  return l;
}
inline GeometricSe3Law make_se3_law(const Config& cfg) {
  GeometricSe3Law l;
  l.model = model_vehicle(cfg.vehicle, cfg.model);
  l.gains = cfg.se3;
  return l;
}

/// The ideal plant for `law` with cfg's vehicle, targets and impulses (those of make_loop).
template <class Law>
IdealLoop<Law> make_ideal_loop(const Config& cfg, const Law& law) {
  const DoubleVarpLoop env = make_loop(cfg);
  IdealLoop<Law> s;
  s.vehicle = cfg.vehicle;
  s.law = law;
  s.exact_model = same_model(law.model, cfg.vehicle);
  s.targets = env.targets;
  s.impulses = env.impulses;
  return s;
}

/// The rotors plant for `law` (Motors: cfg.vehicle.motor_tau > 0, which the caller checks).
template <class Law, bool Motors>
RotorLoop<Law, Motors> make_rotor_loop(const Config& cfg, const Law& law) {
  const DoubleVarpLoop env = make_loop(cfg);
  RotorLoop<Law, Motors> s;
  s.vehicle = cfg.vehicle;
  s.law = law;
  s.targets = env.targets;
  s.impulses = env.impulses;
  return s;
}

/// Call f(sys, x0) with the system of cfg (controller.law, controller.plant, vehicle.motor_tau)
/// and its initial state (initial_state(cfg) extended by the law's reference system and the
/// motors); returns f's result (every branch must return the same type). sys is a mutable
/// local. Throws ConfigError for an unknown law or plant (validate(cfg) rejects them first).
template <class F>
decltype(auto) visit_system(const Config& cfg, F&& f) {
  const auto with_law = [&](const auto& law) -> decltype(auto) {
    using Law = std::decay_t<decltype(law)>;
    const State x0 = initial_state(cfg);
    if (cfg.controller.plant == "rotors") {
      if (cfg.vehicle.motor_tau > 0.0) {
        auto sys = make_rotor_loop<Law, true>(cfg, law);
        const auto x = sys.initial(x0);
        return f(sys, x);
      }
      auto sys = make_rotor_loop<Law, false>(cfg, law);
      const auto x = sys.initial(x0);
      return f(sys, x);
    }
    if (cfg.controller.plant != "ideal")
      throw ConfigError("--controller.plant: unknown plant '" + cfg.controller.plant + "'");
    auto sys = make_ideal_loop(cfg, law);
    const auto x = sys.initial(x0);
    return f(sys, x);
  };
  const std::string& law = cfg.controller.law;
  if (law == "double-varp" || law == "double-varp-damped") return with_law(make_varp_law(cfg));
  if (law == "so3-varp-full") return with_law(make_so3_full_law(cfg));
  if (law == "geometric-se3") return with_law(make_se3_law(cfg));
  throw ConfigError("--controller.law: unknown control law '" + law + "'");
}

/// The hover point of sys at target q_t: R = I, W = 0, q = q_t, v = 0, the law's reference system
/// at rest there (so3-varp-full: e = 0, W_m = 0) and the motors at the speeds the instantaneous
/// allocation commands there. An equilibrium of every ideal loop and of the rotors loops without
/// model mismatch (the vertical channel of a VARP law with a mass mismatch settles elsewhere:
/// check with local_field of linearize.hpp).
template <class Sys>
typename Sys::state_type hover_state(const Sys& sys, const Vec3& q_t) {
  State h;
  q(h) = q_t;
  return sys.initial(h);
}

}  // namespace varp
