#include "flight.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "flight_run.hpp"
#include "varp/random.hpp"

namespace varp {

const char* to_string(FlightStatus s) {
  switch (s) {
    case FlightStatus::ok: return "ok";
    case FlightStatus::diverged: return "diverged";
    case FlightStatus::undefined_state: return "undefined_state";
    case FlightStatus::integrator_failure: return "integrator_failure";
  }
  return "?";
}

const std::vector<std::string>& integrator_names() { return scheme_names(); }

IntegratorOptions integrator_options(const SimOptions& sim) {
  IntegratorOptions opt;
  opt.dt = sim.dt;
  opt.rtol = sim.rtol;
  opt.atol = sim.atol;
  opt.dt_max = sim.dt_max;
  opt.dt_min = sim.dt_min;
  opt.psi_max = sim.psi_max;
  return opt;
}

namespace {
struct MetricDef {
  const char* name;
  std::optional<double> (*get)(const Summary&);
};
const std::vector<MetricDef>& metric_defs() {
  using O = std::optional<double>;
  static const std::vector<MetricDef> defs{
      {"time_to_target", [](const Summary& s) { return s.time_to_target; }},
      {"first_arrival", [](const Summary& s) { return s.first_arrival; }},
      {"final_distance", [](const Summary& s) { return O(s.final_distance); }},
      {"targets_reached", [](const Summary& s) { return O(s.targets_reached); }},
      {"max_tilt_deg", [](const Summary& s) { return O(s.max_tilt_deg); }},
      {"peak_effort", [](const Summary& s) { return O(s.peak_effort); }},
      {"integrated_effort", [](const Summary& s) { return O(s.integrated_effort); }},
      {"min_rotor_speed", [](const Summary& s) { return O(s.min_rotor_speed); }},
      {"max_rotor_speed", [](const Summary& s) { return O(s.max_rotor_speed); }},
      {"realizable", [](const Summary& s) { return O(s.realizable ? 1.0 : 0.0); }},
      {"unrealizable_time", [](const Summary& s) { return O(s.unrealizable_time); }},
      {"max_hdot_torque", [](const Summary& s) { return O(s.max_hdot_torque); }},
      {"max_orthogonality_defect", [](const Summary& s) { return O(s.max_orthogonality_defect); }},
      {"t_end", [](const Summary& s) { return O(s.t_end); }},
      {"ok", [](const Summary& s) { return O(s.status == FlightStatus::ok ? 1.0 : 0.0); }},
      {"steps", [](const Summary& s) { return O(static_cast<double>(s.steps)); }},
      {"rhs_evals", [](const Summary& s) { return O(static_cast<double>(s.rhs_evals)); }},
      {"saturation_time_1", [](const Summary& s) { return O(s.saturation_time[0]); }},
      {"saturation_time_2", [](const Summary& s) { return O(s.saturation_time[1]); }},
      {"saturation_time_3", [](const Summary& s) { return O(s.saturation_time[2]); }},
      {"saturation_time_4", [](const Summary& s) { return O(s.saturation_time[3]); }},
      {"saturation_time", [](const Summary& s) { return O(s.max_saturation_time()); }},
      {"max_torque_error", [](const Summary& s) { return O(s.max_torque_error); }},
      {"max_thrust_error", [](const Summary& s) { return O(s.max_thrust_error); }},
      {"met_target", [](const Summary& s) { return O(s.met_target() ? 1.0 : 0.0); }},
      {"itae", [](const Summary& s) { return O(s.itae); }},
      {"band_violation", [](const Summary& s) { return O(s.limits.band_violation); }},
      {"min_w2", [](const Summary& s) { return O(s.limits.min_w2); }},
      {"min_r33", [](const Summary& s) { return O(s.limits.min_r33); }},
  };
  return defs;
}
}  // namespace

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& d : metric_defs()) v.emplace_back(d.name);
    return v;
  }();
  return names;
}

std::optional<double> summary_metric(const Summary& s, const std::string& name) {
  for (const auto& d : metric_defs())
    if (name == d.name) return d.get(s);
  std::string valid;
  for (const auto& n : metric_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown metric '" + name + "' (valid: " + valid + ")");
}

DoubleVarpLoop make_loop(const Config& cfg) {
  DoubleVarpLoop loop;
  loop.vehicle = cfg.vehicle;
  loop.gains = cfg.gains;
  loop.tau2_frame = cfg.controller.tau2_frame;
  loop.targets.points.assign(1, cfg.target.q);
  for (const auto& p : cfg.target.list) loop.targets.points.push_back(p);
  loop.targets.mode = cfg.target.mode;
  loop.targets.radius = cfg.target.radius;
  if (cfg.target.mode == TargetMode::timed) {
    loop.targets.switch_times = cfg.target.times;
    if (loop.targets.switch_times.empty() && loop.targets.size() > 1)
      loop.targets.switch_times = random_switch_times(loop.targets.size() - 1, cfg.target.gap_min,
                                                      cfg.target.gap_max, derive_seed(cfg.sim.seed, 1));
  }
  loop.impulses = cfg.disturbance.impulses;
  if (cfg.disturbance.random_count > 0) {  // random impulses (config.hpp), after the configured ones
    Rng rng(derive_seed(cfg.sim.seed, 2));
    const double f = cfg.disturbance.random_force;
    for (int k = 0; k < cfg.disturbance.random_count; ++k) {
      Impulse imp;
      imp.t_hit = rng.uniform(cfg.disturbance.random_t_min, cfg.disturbance.random_t_max);
      for (int i = 0; i < 3; ++i) imp.F[i] = rng.uniform(-f, f);
      loop.impulses.push_back(imp);
    }
  }
  const double dur = cfg.disturbance.duration > 0.0 ? cfg.disturbance.duration : cfg.sim.dt;  // eq. (72)
  for (auto& i : loop.impulses)
    if (!(i.duration > 0.0)) i.duration = dur;
  return loop;
}

State initial_state(const Config& cfg) {
  State s;
  Vec3 rotvec = cfg.init.rotvec, omega = cfg.init.omega, vel = cfg.init.v;
  if (cfg.init.random) {
    Rng rng(derive_seed(cfg.sim.seed, 0));
    const double tilt = rng.uniform(0.0, cfg.init.tilt_max_deg) * so3::kPi / 180.0;
    const double phi = rng.uniform(-so3::kPi, so3::kPi);
    const double yaw_max = cfg.init.yaw_max_deg * so3::kPi / 180.0;
    const double yaw = rng.uniform(-yaw_max, yaw_max);
    const Mat3 R0 = so3::Exp(yaw * Vec3::UnitZ()) * so3::Exp(tilt * Vec3(std::cos(phi), std::sin(phi), 0.0));
    rotvec = so3::Log(R0);
    omega = rng.unit_vector() * cfg.init.omega_max * std::cbrt(rng.uniform());
    vel = rng.unit_vector() * cfg.init.v_max * std::cbrt(rng.uniform());
  }
  s.R = so3::Exp(rotvec);
  W(s) = omega;
  q(s) = cfg.init.q;
  v(s) = vel;
  return s;
}

std::string trivial_flight_reason(const Config& cfg) {
  if (cfg.init.random || !cfg.target.list.empty() || !cfg.disturbance.impulses.empty() ||
      cfg.disturbance.random_count > 0)
    return {};
  const bool at_rest = visit_system(cfg, [](const auto& sys, const auto& x0) {
    typename std::decay_t<decltype(sys)>::deriv_type d;
    sys(x0, 0.0, d);
    return d.xi.isZero(0.0) && d.x.isZero(0.0);
  });
  if (!at_rest) return {};
  return "the flight starts at an equilibrium: the drone is at rest at its target (init.q = target.q = " +
         detail::fmt(cfg.target.q.x()) + "," + detail::fmt(cfg.target.q.y()) + "," + detail::fmt(cfg.target.q.z()) +
         " m, level, no impulse), so it never moves and every result would be zero; pass --scenario NAME "
         "('varp scenarios' lists them), a --config file, or move the start or the target (--init.q, "
         "--target.q)";
}

Summary run_flight(const Config& cfg, TrajectorySink* sink) {
  const std::string& law = cfg.controller.law;
  if (law == "double-varp" || law == "double-varp-damped") return detail::fly_varp(cfg, sink);
  if (law == "so3-varp-full") return detail::fly_so3_full(cfg, sink);
  if (law == "geometric-se3") return detail::fly_se3(cfg, sink);
  throw ConfigError("--controller.law: unknown control law '" + law + "'");
}

}  // namespace varp
