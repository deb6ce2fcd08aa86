// Internal to the flight runner (flight.cpp, flight_<law>.cpp): the observer of a flight, generic
// over the system, and the driver that integrates one system with the configured scheme.
// run_flight (flight.cpp) dispatches on controller.law to fly_<law>, each in its own translation
// unit (the schemes are instantiated per system type: splitting keeps compile units small).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "flight.hpp"
#include "systems.hpp"
#include "varp/allocation.hpp"
#include "varp/integrators/registry.hpp"
#include "varp/plant_loop.hpp"

namespace varp::detail {

Summary fly_varp(const Config& cfg, TrajectorySink* sink);      // flight_varp.cpp
Summary fly_so3_full(const Config& cfg, TrajectorySink* sink);  // flight_so3.cpp
Summary fly_se3(const Config& cfg, TrajectorySink* sink);       // flight_se3.cpp

inline std::string fmt(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

/// Observer of a flight: the physical outputs (sys.outputs: eq. 69 torque, rotor speeds, thrust,
/// saturation) at every accepted state, the metrics, the recorded rows and the stop conditions.
/// On the ideal plant the rotor speeds are a report (IdealLoop::outputs resolves the algebraic
/// loop of eq. 69 over steps, README "rotor-inertia term"); on the rotors plant they act.
template <class Sys>
class FlightMonitor {
 public:
  using state_type = typename Sys::state_type;

  FlightMonitor(const Config& cfg, const Sys& sys, TrajectorySink* sink, Summary& sum)
      : cfg_(cfg), sys_(sys), sink_(sink), sum_(sum), reached_(sys.targets.size(), false) {}

  bool operator()(double t, const state_type& x) {
    FlightSample s;
    s.t = t;
    s.x = physical_state(x);
    s.target_index = sys_.targets.current_index(t);
    s.target = sys_.targets.current(t);
    const Vec3 eps = s.target - q(s.x);
    s.dist = eps.norm();
    sum_.t_end = t;
    if (!x.R.allFinite() || !x.x.allFinite()) return stop(s, FlightStatus::diverged, "the state is not finite");
    sum_.max_orthogonality_defect =
        std::max(sum_.max_orthogonality_defect, so3::orthogonality_defect(x.R));
    if (Sys::kNeedsUpright && !is_upright(x.R))
      return stop(s, FlightStatus::undefined_state,
                  "R33 = " + fmt(x.R(2, 2)) + " <= 0: the drone is upside down and the thrust of eq. (52) is undefined");
    if (s.dist > cfg_.sim.max_dist)
      return stop(s, FlightStatus::diverged,
                  "distance to target " + fmt(s.dist) + " m exceeds sim.max_dist = " + fmt(cfg_.sim.max_dist) + " m");
    if constexpr (Sys::K > 0)  // the law's reference coordinates (so3-varp-full)
      if (const std::string why = sys_.invalid_reason(x); !why.empty())
        return stop(s, FlightStatus::diverged, why);

    const StepOutputs o = sys_.outputs(x, t, mem_);
    s.eta = o.eta;
    s.tau = o.tau_cmd;
    s.w2 = o.w2;
    for (int i = 0; i < 4; ++i) s.rpm[i] = rad_to_rpm(o.w[i]);  // eq. (70)
    s.effort = control_effort(sys_.vehicle, s.tau);           // eq. (50)
    s.tilt_deg = inclination(x.R) * 180.0 / so3::kPi;
    s.thrust_cmd = o.thrust_cmd;
    s.thrust_real = o.thrust_real;
    s.net_cmd = o.net_cmd;
    s.net_real = o.net_real;
    s.saturated = o.saturated;

    update_metrics(s, o.w_alloc, o.hdot_torque);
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
  bool stop(const FlightSample& s, FlightStatus status, const std::string& why) {
    sum_.limits.add_attitude(s.x.R);  // an upside-down stop counts in the R33 margin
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
    last_.thrust_cmd = last_.thrust_real = nan;
    last_.net_cmd.setConstant(nan);
    last_.net_real.setConstant(nan);
    recorded_last_ = false;
    ++n_;
    return false;
  }

  /// w: the allocated speeds (NaN where w^2 < 0): realizable, min/max_rotor_speed are about the
  /// allocation (the command) on every plant.
  void update_metrics(const FlightSample& s, const Vec4& w, double hdot_norm) {
    const auto& tg = sys_.targets;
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
    if (!first_) sum_.itae += 0.5 * (s.t * s.dist + t_prev_ * last_.dist) * (s.t - t_prev_);
    sum_.limits.add_rotors(s.w2, sys_.vehicle.w_min, sys_.vehicle.w_max);
    sum_.limits.add_attitude(s.x.R);
    sum_.max_hdot_torque = std::max(sum_.max_hdot_torque, hdot_norm);
    sum_.max_torque_error = std::max(sum_.max_torque_error, (s.net_real - s.net_cmd).norm());
    sum_.max_thrust_error = std::max(sum_.max_thrust_error, std::fabs(s.thrust_real - s.thrust_cmd));
    if (!first_)
      for (std::size_t i = 0; i < 4; ++i)
        if (s.saturated[i]) sum_.saturation_time[i] += s.t - t_prev_;
    const VehicleParams& p = sys_.vehicle;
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
  const Sys& sys_;
  TrajectorySink* sink_;
  Summary& sum_;
  std::vector<bool> reached_;
  std::optional<double> inside_since_;
  FlightSample last_;
  ReportMemory mem_;
  double t_prev_ = 0.0;
  std::size_t n_ = 0;
  bool first_ = true, first_speed_ = true, recorded_last_ = false;
};

/// Integrate sys from x with cfg's scheme and options, observed by a FlightMonitor.
template <class Sys>
Summary fly(const Config& cfg, Sys& sys, typename Sys::state_type x, TrajectorySink* sink) {
  Summary sum;
  sum.integrator = cfg.sim.integrator;
  sum.law = cfg.controller.law;
  sum.plant = cfg.controller.plant;
  sum.init_rotvec = so3::Log(x.R);
  sum.init_omega = x.x.template segment<3>(0);
  sum.init_v = x.x.template segment<3>(6);
  FlightMonitor<Sys> monitor(cfg, sys, sink, sum);
  try {
    sum.stats = run_scheme(cfg.sim.integrator, sys, x, 0.0, cfg.sim.tf, integrator_options(cfg.sim), monitor);
  } catch (const std::invalid_argument& e) {
    // Unknown names are the integrator's; other invalid options name themselves (sim.rtol, ...).
    const std::string what = e.what();
    throw ConfigError(what.rfind("unknown integrator", 0) == 0 ? "--sim.integrator: " + what : what);
  } catch (const IntegratorFailure& e) {
    sum.status = FlightStatus::integrator_failure;
    sum.t_end = e.t;
    sum.reason = e.what();
  }
  // A flight that was neither stopped nor carried to sim.tf did not happen as asked: never "ok".
  if (sum.status == FlightStatus::ok && !sum.stats.stopped && !(sum.stats.t_end >= cfg.sim.tf)) {
    sum.status = FlightStatus::integrator_failure;
    sum.reason = cfg.sim.integrator + " ended at t = " + fmt(sum.stats.t_end) + " s after " +
                 std::to_string(sum.stats.steps) + " steps, before sim.tf = " + fmt(cfg.sim.tf) + " s";
  }
  sum.steps = sum.stats.steps;
  sum.rhs_evals = sum.stats.rhs_evals;
  monitor.flush();
  return sum;
}

/// fly() for the system of one law (the plant chosen by cfg): the body of each fly_<law>.
template <class Law>
Summary fly_law(const Config& cfg, const Law& law, TrajectorySink* sink) {
  const State x0 = initial_state(cfg);
  if (cfg.controller.plant == "rotors") {
    if (cfg.vehicle.motor_tau > 0.0) {
      auto sys = make_rotor_loop<Law, true>(cfg, law);
      return fly(cfg, sys, sys.initial(x0), sink);
    }
    auto sys = make_rotor_loop<Law, false>(cfg, law);
    return fly(cfg, sys, sys.initial(x0), sink);
  }
  auto sys = make_ideal_loop(cfg, law);
  return fly(cfg, sys, sys.initial(x0), sink);
}

}  // namespace varp::detail
