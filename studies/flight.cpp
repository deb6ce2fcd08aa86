#include "flight.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "varp/allocation.hpp"
#include "varp/integrators/registry.hpp"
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

namespace {

std::string fmt(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

/// Observer of a flight: the physical outputs of eq. (69)-(70) at every accepted state, the
/// metrics, the recorded rows and the stop conditions.
///
/// The algebraic loop of eq. (69) (NOTES.md): tau_VARP needs beta = [[h]] and betadot, which depend
/// on the rotor speeds that the allocation computes from tau_VARP itself. Resolved explicitly:
///  1. h is taken from the rotor speeds allocated at the previous step;
///  2. a first allocation without the betadot term gives speeds w0 and h0 = h(w0);
///  3. betadot = (h0_k - h0_{k-1}) / (t_k - t_{k-1}) (backward difference, 0 at t0), and the final
///     torque tau_VARP = tau0 + betadot is allocated.
/// Feeding the finite difference of the final speeds back instead is unstable: a yaw torque tau_z
/// changes -w1+w2-w3+w4 by tau_z / (2 gamma w_ss), so betadot would amplify tau_z by
/// J_R / (2 gamma w_ss dt) = 12.5 at dt = 0.01 s (README "Rotor-inertia term").
class FlightMonitor {
 public:
  FlightMonitor(const Config& cfg, const DoubleVarpLoop& loop, TrajectorySink* sink, Summary& sum)
      : cfg_(cfg), loop_(loop), sink_(sink), sum_(sum),
        reached_(loop.targets.size(), false) {}

  bool operator()(double t, const State& x) {
    FlightSample s;
    s.t = t;
    s.x = x;
    s.target_index = loop_.targets.current_index(t);
    s.target = loop_.targets.current(t);
    const Vec3 eps = s.target - q(x);
    s.dist = eps.norm();
    sum_.t_end = t;
    if (!x.R.allFinite() || !x.x.allFinite()) return stop(s, FlightStatus::diverged, "the state is not finite");
    sum_.max_orthogonality_defect =
        std::max(sum_.max_orthogonality_defect, so3::orthogonality_defect(x.R));
    if (!is_upright(x.R))
      return stop(s, FlightStatus::undefined_state,
                  "R33 = " + fmt(x.R(2, 2)) + " <= 0: the drone is upside down and the thrust of eq. (52) is undefined");
    if (s.dist > cfg_.sim.max_dist)
      return stop(s, FlightStatus::diverged,
                  "distance to target " + fmt(s.dist) + " m exceeds sim.max_dist = " + fmt(cfg_.sim.max_dist) + " m");

    const VehicleParams& p = loop_.vehicle;
    s.eta = throttle(loop_.gains, eps);
    const VarpTorques tq = varp_torques(loop_.gains, x.R, W(x), eps, loop_.tau2_frame);
    const double R33 = x.R(2, 2);
    if (first_) h_prev_ = Vec3::Zero();
    const Vec3 tau0 = tau_varp(p, tq.Wdot, W(x), h_prev_, Vec3::Zero());           // eq. (69), betadot = 0
    const Vec3 h0 = rotor_momentum(p, clamp_speeds(allocate_squared(p, tau0, s.eta, R33)));
    const Vec3 hdot = first_ ? Vec3::Zero() : Vec3((h0 - h0_prev_) / (t - t_prev_));
    s.tau = tau0 + hdot;                                                             // eq. (69)
    s.w2 = allocate_squared(p, s.tau, s.eta, R33);                                   // eq. (49)
    const Vec4 w = rotor_speeds(s.w2);
    for (int i = 0; i < 4; ++i) s.rpm[i] = rad_to_rpm(w[i]);                         // eq. (70)
    s.effort = control_effort(p, s.tau);                                             // eq. (50)
    s.tilt_deg = inclination(x.R) * 180.0 / so3::kPi;
    h_prev_ = rotor_momentum(p, clamp_speeds(s.w2));
    h0_prev_ = h0;

    update_metrics(s, w, hdot.norm());
    if (sink_ && (n_ % static_cast<std::size_t>(cfg_.sim.record_every) == 0 || t >= cfg_.sim.tf))
      sink_->row(s);
    last_ = s;
    recorded_last_ = (n_ % static_cast<std::size_t>(cfg_.sim.record_every) == 0) || t >= cfg_.sim.tf;
    ++n_;
    t_prev_ = t;
    first_ = false;
    return true;
  }

  /// Write the last state if it was not recorded (a stop between recording instants).
  void flush() {
    if (sink_ && n_ > 0 && !recorded_last_) sink_->row(last_);
  }

 private:
  static Vec4 clamp_speeds(const Vec4& w2) { return w2.cwiseMax(0.0).cwiseSqrt(); }

  bool stop(const FlightSample& s, FlightStatus status, const std::string& why) {
    sum_.status = status;
    sum_.reason = why;
    sum_.final_distance = s.dist;
    last_ = s;  // the stopping state is written by flush(); its outputs are not evaluated (NaN)
    const double nan = std::numeric_limits<double>::quiet_NaN();
    last_.eta = last_.effort = nan;
    last_.tau.setConstant(nan);
    last_.w2.setConstant(nan);
    last_.rpm.setConstant(nan);
    last_.tilt_deg = s.x.R.allFinite() ? inclination(s.x.R) * 180.0 / so3::kPi : nan;
    recorded_last_ = false;
    ++n_;
    return false;
  }

  void update_metrics(const FlightSample& s, const Vec4& w, double hdot_norm) {
    const auto& tg = loop_.targets;
    const int last_index = static_cast<int>(tg.size()) - 1;
    const double tol = cfg_.sim.arrive_tol;
    if (s.dist < tol) reached_[static_cast<std::size_t>(s.target_index)] = true;
    if (tg.mode == TargetMode::on_approach && s.target_index > 0)
      reached_[static_cast<std::size_t>(s.target_index - 1)] = true;  // shifted within radius
    if (s.target_index == last_index && s.dist < tol) {
      if (!inside_since_) inside_since_ = s.t;
      if (!sum_.first_arrival) sum_.first_arrival = s.t;
    } else {
      inside_since_.reset();
    }
    sum_.time_to_target = inside_since_;
    sum_.targets_reached = static_cast<int>(std::count(reached_.begin(), reached_.end(), true));
    sum_.final_distance = s.dist;
    sum_.max_tilt_deg = std::max(sum_.max_tilt_deg, s.tilt_deg);
    sum_.peak_effort = std::max(sum_.peak_effort, s.effort);
    if (!first_) sum_.integrated_effort += 0.5 * (s.effort + last_.effort) * (s.t - t_prev_);
    sum_.max_hdot_torque = std::max(sum_.max_hdot_torque, hdot_norm);
    const VehicleParams& p = loop_.vehicle;
    bool ok = true;
    for (int i = 0; i < 4; ++i) {
      if (!(s.w2[i] >= 0.0)) {
        ok = false;
        continue;
      }
      if (w[i] < p.w_min || w[i] > p.w_max) ok = false;
      if (first_speed_) {
        sum_.min_rotor_speed = sum_.max_rotor_speed = w[i];
        first_speed_ = false;
      }
      sum_.min_rotor_speed = std::min(sum_.min_rotor_speed, w[i]);
      sum_.max_rotor_speed = std::max(sum_.max_rotor_speed, w[i]);
    }
    if (!ok) {
      sum_.realizable = false;
      if (!first_) sum_.unrealizable_time += s.t - t_prev_;
    }
  }

  const Config& cfg_;
  const DoubleVarpLoop& loop_;
  TrajectorySink* sink_;
  Summary& sum_;
  std::vector<bool> reached_;
  std::optional<double> inside_since_;
  FlightSample last_;
  Vec3 h_prev_ = Vec3::Zero(), h0_prev_ = Vec3::Zero();
  double t_prev_ = 0.0;
  std::size_t n_ = 0;
  bool first_ = true, first_speed_ = true, recorded_last_ = false;
};

}  // namespace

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

Summary run_flight(const Config& cfg, TrajectorySink* sink) {
  Summary sum;
  sum.integrator = cfg.sim.integrator;
  DoubleVarpLoop loop = make_loop(cfg);
  State x = initial_state(cfg);
  sum.init_rotvec = so3::Log(x.R);
  sum.init_omega = W(x);
  sum.init_v = v(x);
  FlightMonitor monitor(cfg, loop, sink, sum);
  IntegratorOptions opt;
  opt.dt = cfg.sim.dt;
  opt.rtol = cfg.sim.rtol;
  opt.atol = cfg.sim.atol;
  opt.dt_max = cfg.sim.dt_max;
  opt.dt_min = cfg.sim.dt_min;
  opt.psi_max = cfg.sim.psi_max;
  try {
    sum.stats = run_scheme(cfg.sim.integrator, loop, x, 0.0, cfg.sim.tf, opt, monitor);
  } catch (const std::invalid_argument& e) {
    // Unknown names are the integrator's; other invalid options name themselves (sim.rtol, ...).
    const std::string what = e.what();
    throw ConfigError(what.rfind("unknown integrator", 0) == 0 ? "--sim.integrator: " + what : what);
  } catch (const IntegratorFailure& e) {
    sum.status = FlightStatus::integrator_failure;
    sum.t_end = e.t;
    sum.reason = e.what();
  }
  sum.steps = sum.stats.steps;
  sum.rhs_evals = sum.stats.rhs_evals;
  monitor.flush();
  return sum;
}

}  // namespace varp
