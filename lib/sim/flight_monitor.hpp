// The observer of a flight (FlightMonitor: outputs, metrics, recorded rows, stop conditions),
// generic over the system, and fly(), which integrates one system with the configured scheme
// under it. Used by SystemModel (system_model.hpp), so by every law's translation unit.
#pragma once

#include "varp/sim/number_text.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "varp/sim/flight.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/model/allocation.hpp"
#include "varp/control/repulsive_field.hpp"
#include "varp/model/obstacles.hpp"
#include "varp/integrators/registry.hpp"
#include "varp/loops/loop_outputs.hpp"
#include "varp/model/targets.hpp"

namespace varp::detail {

inline std::string fmt(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

/// Observer of a flight: the physical outputs (sys.outputs: eq. 69 torque, rotor speeds, thrust,
/// saturation) at every accepted state, the metrics, the recorded rows and the stop conditions.
/// On the ideal plant the rotor speeds are a report (IdealLoop::outputs resolves the algebraic
/// loop of eq. 69 over steps, docs/paper-gaps.md); on the rotors plant they act.
template <class Sys>
class FlightMonitor {
 public:
  using state_type = typename Sys::state_type;

  FlightMonitor(const Config& cfg, const Sys& sys, TrajectorySink* sink, Summary& sum)
      : cfg_(cfg), sys_(sys), sink_(sink), sum_(sum), reached_(sys.targets.size(), false),
        w_hover_(sys.vehicle.hover_speed()), spheres_(flight_obstacles(cfg)),
        body_radius_(cfg.vehicle.body_radius) {
    for (const Vec3& r : cfg.attitude.forbidden) forbidden_.push_back(so3::Exp(r));
  }

  bool operator()(double t, const state_type& x) {
    FlightSample& s = slots_[cur_];  // the previous instant's sample is slots_[cur_ ^ 1]
    s.t = t;
    s.x = physical_state(x);
    s.target_index = sys_.targets.current_index(t);
    s.target = sys_.targets.current(t);
    const Vec3 eps = s.target - q(s.x);
    s.dist = eps.norm();
    sum_.t_end = t;
    if (!x.R.allFinite() || !x.x.allFinite()) return stop(s, FlightStatus::diverged, "the state is not finite");
    if (n_ % kDefectEvery == 0) add_defect(x.R);
    if (Sys::kNeedsUpright && !is_upright(x.R))
      return stop(s, FlightStatus::undefined_state,
                  "R33 = " + fmt(x.R(2, 2)) + " <= 0: the drone is upside down and the thrust of eq. (52) is undefined");
    if (s.dist > cfg_.sim.max_dist)
      return stop(s, FlightStatus::diverged,
                  "distance to target " + fmt(s.dist) + " m exceeds sim.max_dist = " + fmt(cfg_.sim.max_dist) + " m");
    if constexpr (Sys::K > 0)  // the law's reference coordinates (so3-varp-full)
      if (const std::string why = sys_.invalid_reason(x); !why.empty())
        return stop(s, FlightStatus::diverged, why);
    if (!spheres_.empty() && !check_clearance(s)) return false;
    if (!forbidden_.empty()) update_forbidden(s);
    if (!spheres_.empty() && !check_trap(s)) return false;

    const StepOutputs o = sys_.outputs(x, t, mem_);
    s.eta = o.eta;
    s.tau = o.tau_cmd;
    s.w2 = o.w2;
    for (int i = 0; i < 4; ++i) s.rpm[i] = rad_to_rpm(o.w[i]);  // eq. (70)
    s.effort = control_effort(sys_.vehicle, s.tau);           // eq. (50)
    s.thrust_cmd = o.thrust_cmd;
    s.thrust_real = o.thrust_real;
    s.net_cmd = o.net_cmd;
    s.net_real = o.net_real;
    s.saturated = o.saturated;

    update_metrics(s, o.w_alloc, o.hdot_torque);
    add_rotor_deviation(o, t);
    update_max_tilt(x.R);
    recorded_last_ = n_ % static_cast<std::size_t>(cfg_.sim.record_every) == 0 || t >= cfg_.sim.tf;
    tilt_pending_ = true;  // the row's tilt, computed only for a row that is written
    if (sink_ && recorded_last_) {
      s.tilt_deg = tilt_deg(x.R);
      tilt_pending_ = false;
      write_row(s);
    }
    cur_ ^= 1;
    ++n_;
    t_prev_ = t;
    first_ = false;
    return true;
  }

  /// At the end of the flight: the orthogonality defect of the last state, and that state's row
  /// if it was not recorded (a stop between recording instants).
  void flush() {
    if (n_ == 0) return;
    FlightSample& last = slots_[cur_ ^ 1];
    if (last.x.R.allFinite()) add_defect(last.x.R);
    if (!sink_ || recorded_last_) return;
    if (tilt_pending_) last.tilt_deg = tilt_deg(last.x.R);
    write_row(last);
  }

  /// A recorded row, its time as the decimal of the step grid (on_step_grid).
  void write_row(FlightSample& s) {
    const double t = s.t;
    s.t = on_step_grid(t, cfg_.sim.dt);
    sink_->row(s);
    s.t = t;
  }

 private:
  static double tilt_deg(const Mat3& R) { return inclination(R) * 180.0 / so3::kPi; }

  /// max_orthogonality_defect, |R^T R - I|_F, is sampled every kDefectEvery accepted states and at
  /// the last one (flush): the defect of a Lie-group scheme grows by round-off only, like a random
  /// walk, so its maximum is that of the samples to within the growth of a few steps, and a scheme
  /// that leaves SO(3) (euler-embedded) is caught as surely.
  static constexpr std::size_t kDefectEvery = 16;
  void add_defect(const Mat3& R) {
    sum_.max_orthogonality_defect = std::max(sum_.max_orthogonality_defect, so3::orthogonality_defect(R));
  }

  /// max_tilt_deg, the largest tilt_deg(R) over the accepted states, without evaluating the tilt
  /// (a hypot and an atan2) where it cannot be the largest. The tilt atan2(h, R33), h = |(R13,
  /// R23)|, grows as R33 falls, up to the defect of the third column, D = |h^2 + R33^2 - 1|: a
  /// state with R33 > r_b + d, r_b the R33 of the largest so far (> 1/2) and d = 2 (D + D_b) / r_b
  /// + 1e-12, has h^2 <= 1 - R33^2 + D < h_b^2 - 1e-12 and so a tilt below the largest by far more
  /// than the rounding of either. The maximum is the one evaluating every state gives, to the bit.
  void update_max_tilt(const Mat3& R) {
    const double r33 = R(2, 2);
    const double col = std::fabs(R(0, 2) * R(0, 2) + R(1, 2) * R(1, 2) + r33 * r33 - 1.0);
    if (tilt_r33_ > 0.5 && r33 > tilt_r33_ + 2.0 * (col + tilt_col_) / tilt_r33_ + 1e-12) return;
    const double tilt = tilt_deg(R);
    if (tilt > sum_.max_tilt_deg) {
      sum_.max_tilt_deg = tilt;
      tilt_r33_ = r33;
      tilt_col_ = col;
    }
  }

  /// min_clearance over the chord from the previous accepted position to this one (closed form,
  /// obstacles.hpp), and the collision stop when it is negative, at the time the chord enters the
  /// obstacle (linear in time along the chord).
  bool check_clearance(FlightSample& s) {
    const Vec3 b = q(static_cast<const State&>(s.x));
    s.clearance = min_clearance(spheres_, body_radius_, b).m;
    Vec3 a = b;
    if (!first_) a = q(static_cast<const State&>(slots_[cur_ ^ 1].x));
    const double t0 = first_ ? s.t : t_prev_;
    const Clearance c = min_clearance_on_chord(spheres_, body_radius_, a, b);
    if (!sum_.min_clearance || c.m < sum_.min_clearance->m)
      sum_.min_clearance = MinClearance{c.m, c.obstacle, t0 + c.u * (s.t - t0)};
    if (!(c.m < 0.0)) return true;
    // The first obstacle the chord enters (the deepest one need not be the first).
    double u_hit = 1.0;
    int hit = c.obstacle;
    for (std::size_t j = 0; j < spheres_.size(); ++j) {
      const double u = nearest_on_segment(a, b, spheres_[j].c_W);
      if (!(clearance(spheres_[j], body_radius_, a + u * (b - a)) < 0.0)) continue;
      const double ue = chord_entry(spheres_[j], body_radius_, a, b);
      if (ue < u_hit || (ue == u_hit && static_cast<int>(j) < hit)) {
        u_hit = ue;
        hit = static_cast<int>(j);
      }
    }
    const double t_hit = t0 + u_hit * (s.t - t0);
    const Sphere& o = spheres_[static_cast<std::size_t>(hit)];
    // The configured spheres come first, then the random ones (flight_obstacles).
    const int configured = static_cast<int>(cfg_.obstacles.spheres.size());
    const std::string item = hit < configured ? "obstacles.spheres item " + std::to_string(hit + 1)
                                              : "random sphere " + std::to_string(hit - configured + 1);
    return stop(s, FlightStatus::collision,
                "collision with obstacle " + std::to_string(hit) + " (" + item + ", centre " + fmt(o.c_W.x()) + "," + fmt(o.c_W.y()) + "," +
                    fmt(o.c_W.z()) + ", radius " + fmt(o.radius_m) + " m) at t = " + fmt(t_hit) +
                    " s: clearance " + fmt(c.m) + " m");
  }

  /// min_forbidden_distance: d(R, R_k) = sqrt(2) |Log(R^T R_k)| (eq. 3) over the accepted states.
  void update_forbidden(const FlightSample& s) {
    for (std::size_t k = 0; k < forbidden_.size(); ++k) {
      const double d = so3::dist(s.x.R, forbidden_[k]);
      if (!sum_.min_forbidden_distance || d < sum_.min_forbidden_distance->rad)
        sum_.min_forbidden_distance = MinForbiddenDistance{d, static_cast<int>(k), s.t};
    }
  }

  /// Trapped (docs/obstacles.md): over the last sim.trap_time seconds of accepted states the
  /// largest speed stayed below sim.trap_speed, the distance to the current target above
  /// sim.arrive_tol, and the obstacles' repulsion cancelled at least half of the attraction in the
  /// law's own channels (repulsive_field.hpp), in metres of equivalent displacement: the tilt
  /// steers along the horizontal part of G eps + f_rep / C2, the throttle (eq. 63) along
  /// eps_z + f_rep,z / C2, without the Gaussian; balanced when |r| <= |a| / 2 with
  /// a = (G eps_x, G eps_y, eps_z) and r = a + f_rep / C2 (near an equilibrium of the law other
  /// than the target). The last condition tells a stall from the paper's law's slow final
  /// approach, which also creeps below 0.02 m/s for seconds a few centimetres from its target.
  /// trap_from_ is the last instant that was not so.
  bool check_trap(FlightSample& s) {
    const Vec3 p = q(static_cast<const State&>(s.x));
    const double speed = v(static_cast<const State&>(s.x)).norm();
    const Vec3 eps = s.target - p;
    const Gains& g = cfg_.gains;
    const double G = std::exp(-eps.squaredNorm() / g.l2);
    const Vec3 a_m(G * eps.x(), G * eps.y(), eps.z());  // eq. (67)'s tilt drive / C2, eq. (63)'s eps_z
    const Vec3 r_m = a_m + obstacle_push(spheres_, body_radius_, p) / g.C2;
    const bool balanced = r_m.norm() <= 0.5 * a_m.norm();
    if (first_ || !(speed < cfg_.sim.trap_speed) || !(s.dist > cfg_.sim.arrive_tol) || !balanced) {
      trap_from_ = s.t;
      return true;
    }
    if (s.t - trap_from_ < cfg_.sim.trap_time) return true;
    return stop(s, FlightStatus::trapped,
                "trapped at t = " + fmt(s.t) + " s at q = " + fmt(p.x()) + "," + fmt(p.y()) + "," + fmt(p.z()) +
                    " m, " + fmt(s.dist) + " m from the target: speed below sim.trap_speed = " +
                    fmt(cfg_.sim.trap_speed) + " m/s for sim.trap_time = " + fmt(cfg_.sim.trap_time) +
                    " s where the obstacles' repulsion balances the attraction (a local minimum of the potential)");
  }

  bool stop(FlightSample& s, FlightStatus status, const std::string& why) {
    sum_.limits.add_attitude(s.x.R);  // an upside-down stop counts in the R33 margin
    sum_.status = status;
    sum_.reason = why;
    sum_.final_distance = s.dist;
    // The stopping state is written by flush(); its outputs are not evaluated (NaN).
    const double nan = std::numeric_limits<double>::quiet_NaN();
    s.eta = s.effort = nan;
    s.tau.setConstant(nan);
    s.w2.setConstant(nan);
    s.rpm.setConstant(nan);
    s.tilt_deg = s.x.R.allFinite() ? tilt_deg(s.x.R) : nan;
    s.thrust_cmd = s.thrust_real = nan;
    s.net_cmd.setConstant(nan);
    s.net_real.setConstant(nan);
    s.saturated = {};
    recorded_last_ = false;
    tilt_pending_ = false;
    cur_ ^= 1;
    ++n_;
    return false;
  }

  /// w: the allocated speeds (NaN where w^2 < 0): realizable, min/max_rotor_speed are about the
  /// allocation (the command) on every plant.
  void update_metrics(const FlightSample& s, const Vec4& w, double hdot_norm) {
    const FlightSample& last = slots_[cur_ ^ 1];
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
    keep_station(s, last);
    sum_.time_to_target = inside_since_;
    sum_.targets_reached = static_cast<int>(std::count(reached_.begin(), reached_.end(), true));
    sum_.final_distance = s.dist;
    sum_.peak_effort = std::max(sum_.peak_effort, s.effort);
    if (!first_) sum_.integrated_effort += 0.5 * (s.effort + last.effort) * (s.t - t_prev_);
    if (!first_) sum_.itae += 0.5 * (s.t * s.dist + t_prev_ * last.dist) * (s.t - t_prev_);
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

  /// station_keeping: from the first arrival on, the largest distance and the time average of the
  /// distance (trapezoidal over the accepted states, like itae). After it the current target is the
  /// final one (targets only advance), so s.dist is the distance to it.
  void keep_station(const FlightSample& s, const FlightSample& last) {
    if (!sum_.first_arrival) return;
    if (!sum_.station_keeping) {
      sum_.station_keeping = StationKeeping{s.t, s.dist, s.dist};
      keep_integral_ = 0.0;
      return;
    }
    StationKeeping& k = *sum_.station_keeping;
    keep_integral_ += 0.5 * (s.dist + last.dist) * (s.t - t_prev_);
    k.max_m = std::max(k.max_m, s.dist);
    if (s.t > k.from_s) k.mean_m = keep_integral_ / (s.t - k.from_s);
  }

  /// integrated_rotor_deviation, trapezoidal like integrated_effort, of rotor_deviation over the
  /// speeds trajectory.csv reports (applied on the rotors plant, allocated on the ideal one); an
  /// allocation with w^2 < 0 (NaN speed) counts as its signed speed -sqrt|w^2|, so the integral
  /// stays finite and grows with how unrealizable the command was.
  void add_rotor_deviation(const StepOutputs& o, double t) {
    Vec4 w = o.w;
    for (int i = 0; i < 4; ++i)
      if (std::isnan(w[i])) w[i] = FlightLimits::signed_speed(o.w2[i]);
    const double dev = rotor_deviation(w, w_hover_);
    if (!first_) sum_.integrated_rotor_deviation += 0.5 * (dev + dev_prev_) * (t - t_prev_);
    dev_prev_ = dev;
  }

  const Config& cfg_;
  const Sys& sys_;
  TrajectorySink* sink_;
  Summary& sum_;
  std::vector<bool> reached_;
  std::optional<double> inside_since_;
  std::array<FlightSample, 2> slots_;  // this instant's sample and the previous one, alternating
  int cur_ = 0;
  ReportMemory mem_;
  double t_prev_ = 0.0;
  double keep_integral_ = 0.0;  // keep_station: int dist dt since the first arrival (m s)
  double w_hover_, dev_prev_ = 0.0;  // add_rotor_deviation
  double tilt_r33_ = std::numeric_limits<double>::infinity(), tilt_col_ = 0.0;  // update_max_tilt
  std::size_t n_ = 0;
  bool first_ = true, first_speed_ = true, recorded_last_ = false, tilt_pending_ = false;
  std::vector<Sphere> spheres_;  // flight_obstacles(cfg), as the law sees them: min_clearance, collision
  double body_radius_;           // the vehicle's (not the model's): the clearance is physical
  std::vector<Mat3> forbidden_;  // R_k = Exp(rotvec_k): min_forbidden_distance
  double trap_from_ = 0.0;       // check_trap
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
    sum.stats = integrate(cfg.sim.integrator, sys, x, 0.0, cfg.sim.tf, integrator_options(cfg.sim),
                          ObserverRef<typename Sys::state_type>(monitor));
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
  // The times a person reads, as the decimals of the step grid (52.62 s, not 52.620000000000005).
  sum.t_end = on_step_grid(sum.t_end, cfg.sim.dt);
  sum.stats.t_end = on_step_grid(sum.stats.t_end, cfg.sim.dt);
  for (std::optional<double>* t : {&sum.first_arrival, &sum.time_to_target})
    if (*t) **t = on_step_grid(**t, cfg.sim.dt);
  if (sum.station_keeping) sum.station_keeping->from_s = *sum.first_arrival;
  return sum;
}

}  // namespace varp::detail
