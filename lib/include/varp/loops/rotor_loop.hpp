// The rotors plant (controller.plant = rotors) closing the loop of a law: allocation, rotor band,
// optional first-order motors and eq. (26) with the true parameters. See ideal_loop.hpp for the
// plants as systems, the rotor-momentum estimates of eq. (69) and the sampled controller.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "varp/control/law.hpp"
#include "varp/control/double_varp.hpp"
#include "varp/loops/command_memo.hpp"
#include "varp/loops/loop_outputs.hpp"
#include "varp/loops/sampled_controller.hpp"
#include "varp/loops/sensor_noise.hpp"
#include "varp/model/allocation.hpp"
#include "varp/model/disturbance.hpp"
#include "varp/model/quadcopter.hpp"
#include "varp/model/targets.hpp"
#include "varp/model/vehicle.hpp"
#include "varp/model/wind.hpp"

namespace varp {

template <class Law, bool Motors>
struct RotorLoop {
  static constexpr int K = Law::kExtra;
  static constexpr int N = 9 + K + (Motors ? 4 : 0);
  static constexpr int kMotors = 9 + K;  // offset of the motor states
  static constexpr bool kNeedsUpright = Law::kNeedsUpright;
  using state_type = LieState<N>;
  using deriv_type = LieTangent<N>;

  VehicleParams vehicle;  // the true parameters (band, motor_tau)
  Law law;                // with its model parameters
  TargetSchedule targets;
  std::vector<Impulse> impulses;
  Wind wind;  // the air the drag acts against (none: still air)

  /// Everything at one state: the command, the controller's h and hdot, the allocation, the
  /// applied speeds and their rates. The single place where the loop's outputs are computed.
  struct Eval {
    LawCommand c;
    VecN<K> zdot;
    Vec3 h_c = Vec3::Zero(), hdot_c = Vec3::Zero();  // the controller's rotor momentum and rate
    Vec3 tau_cmd = Vec3::Zero();
    Vec4 w2 = Vec4::Zero();    // allocated squared speeds
    Vec4 w = Vec4::Zero();     // applied speeds (the motor states with motors)
    Vec4 wdot = Vec4::Zero();  // motor rates (0 for instantaneous motors)
    bool sat[4] = {false, false, false, false};
  };

  static constexpr int kHeld = 4 + K;  // the held command [w_cmd, zdot]
  using Held = VecN<kHeld>;
  /// One sample of the sampled controller: the evaluation at the seen state (h_c, hdot_c from the
  /// motor states as in the continuous loop), the angular velocity it saw and the held vector.
  struct Sample {
    Eval e;
    Vec3 W_seen = Vec3::Zero();
    Held u = Held::Zero();
  };

  /// The evaluation at (s, t), from the memo when s and the target are those of the last call
  /// (outputs() at an accepted state, then the next step's first stage there: command_memo.hpp).
  const Eval& evaluate(const state_type& s, double t) const {
    const Vec3 q_t = targets.current(t);
    if (const Eval* hit = memo_.find(s, q_t)) return *hit;
    return memo_.store(s, q_t, evaluate_at(s, q_t));
  }

  Eval evaluate_at(const state_type& s, const Vec3& q_t) const {
    Eval e;
    const Vec3 Wb = s.x.template segment<3>(0);
    e.c = law.command(s.R, Wb, s.x.template segment<3>(3), s.x.template segment<3>(6),
                      detail::extras<K>(s), q_t, &e.zdot);
    const VehicleParams& m = law.model;
    if constexpr (Motors) {
      const double tau_m = vehicle.motor_tau;
      e.w = s.x.template segment<4>(kMotors);
      if (e.c.varp) {
        e.h_c = rotor_momentum(m, e.w);
        const Vec3 tau0 = command_torque(m, e.c, Wb, e.h_c, Vec3::Zero());
        // physical: the exact rate (consistent_hdot); paper: none can be consistent, hdot_c = 0.
        if (m.rotor_spin == RotorSpin::physical)
          e.hdot_c = Vec3(0.0, 0.0, consistent_hdot(tau0, e.c.base, e.w));
      }
      e.tau_cmd = command_torque(m, e.c, Wb, e.h_c, e.hdot_c);
      e.w2 = allocate_base(m, e.tau_cmd, e.c.base);
      e.wdot = (clip_speeds(e.w2, vehicle.w_min, vehicle.w_max, e.sat) - e.w) / tau_m;
    } else {
      instantaneous(e, Wb);
    }
    return e;
  }

  void operator()(const state_type& s, double t, deriv_type& d) const {
    if (sampled_.active()) return held_field(s, t, held(s, t).u, d);
    const Eval& e = evaluate(s, t);
    plant_field(s, t, e.w, e.wdot, d);
    if constexpr (K > 0) d.x.template segment<K>(9) = e.zdot;
  }

  double next_event(double t) const {
    return std::min({impulse_next_event(impulses, t), targets.next_event(t), sampled_.next_event(t)});
  }
  /// The target shift, then, sampled, the hold's update (as IdealLoop::after_step).
  bool after_step(double t, const state_type& s) {
    bool changed = targets.update(t, s.x.template segment<3>(3));
    changed = sampled_.update(t, s, sample_fn()) || changed;
    return changed;
  }

  /// Sample at `rate` (Hz; 0 = continuous) with delay (s) and sensor noise (IdealLoop::set_sampling).
  void set_sampling(double rate, double delay, const SensorNoise& noise) { sampled_.set(rate, delay, noise); }
  bool sampled() const { return sampled_.active(); }

  /// What a sample at t computes from the state `seen`: the commanded speeds clipped to the band
  /// (with motors the motors chase them; without, they are the speeds).
  Sample sample_at(const state_type& seen, double t) const {
    Sample k;
    k.e = evaluate_at(seen, targets.current(t));
    k.W_seen = seen.x.template segment<3>(0);
    if constexpr (Motors)
      k.u.template head<4>() = clip_speeds(k.e.w2, vehicle.w_min, vehicle.w_max);
    else
      k.u.template head<4>() = k.e.w;
    if constexpr (K > 0) k.u.template tail<K>() = k.e.zdot;
    return k;
  }

  /// The plant eq. (26) under the held command u.
  void held_field(const state_type& s, double t, const Held& u, deriv_type& d) const {
    Vec4 w, wdot;
    applied(s, u, w, wdot);
    plant_field(s, t, w, wdot, d);
    if constexpr (K > 0) d.x.template segment<K>(9) = u.template tail<K>();
  }

  /// The loop's state from the quadcopter's: the law's reference system at its start and, with
  /// motors, the motors at the speeds the instantaneous allocation gives at t = 0 (no start-up
  /// transient).
  state_type initial(const State& s0) const {
    state_type s;
    s.R = s0.R;
    s.x.template head<9>() = s0.x;
    if constexpr (K > 0) s.x.template segment<K>(9) = law.initial_extras(W(s0));
    if constexpr (Motors) {
      Eval e;
      e.c = law.command(s.R, W(s0), q(s0), v(s0), detail::extras<K>(s), targets.current(0.0));
      instantaneous(e, W(s0));
      s.x.template segment<4>(kMotors) = e.w;
    }
    return s;
  }
  std::string invalid_reason(const state_type& s) const {
    return law.invalid_reason(detail::extras<K>(s));
  }

  /// Sampled: the held command and what the rotors do under it.
  StepOutputs outputs(const state_type& s, double t, ReportMemory&) const {
    if (sampled_.active()) return held_outputs(s, held(s, t));
    const Eval& e = evaluate(s, t);
    const Vec3 Wb = s.x.template segment<3>(0);
    StepOutputs o;
    o.eta = e.c.eta;
    o.thrust_cmd = e.c.thrust;
    o.thrust_real = rotor_thrust(vehicle, e.w);
    o.tau_cmd = e.tau_cmd;
    o.w2 = e.w2;
    o.w_alloc = rotor_speeds(e.w2);
    o.w = e.w;
    for (int i = 0; i < 4; ++i) o.saturated[static_cast<std::size_t>(i)] = e.sat[i];
    o.hdot_torque = e.hdot_c.norm();
    o.net_cmd = e.tau_cmd - e.hdot_c + e.h_c.cross(Wb);
    o.net_real = rotor_torque(vehicle, e.w) - rotor_momentum(vehicle, e.wdot) +
                 rotor_momentum(vehicle, e.w).cross(Wb);
    return o;
  }

 private:
  /// rotor_spin = physical, motors: the controller's hdot_z equal to the motor ODE's rate of the
  /// command it produces, the root u of
  ///   g(u) = u - tau0_z - hdot_z(u),  hdot_z(u) = h_z((clip(alloc(tau0_x, tau0_y, u)) - w) / motor_tau)
  /// (h is along e_z, so only tau_z carries it). With physical spins hdot_z decreases with u
  /// (raising tau_z slows the rotors whose momentum is +e_z), so g' >= 1: one root, within
  /// |u - u0| <= |g(u0)| of any u0. Newton from u0 = tau0_z, kept inside that bracket by bisection
  /// (g has kinks where a rotor clips), to a residual of 1e-14 |tau|, a step of 4 ulps of u (the
  /// round-off floor: 2-3 Newton steps from u0) or 60 rounds.
  double consistent_hdot(const Vec3& tau0, double base, const Vec4& w) const {
    const VehicleParams& m = law.model;
    const double tau_m = vehicle.motor_tau, kz = 1.0 / (4.0 * m.gamma);
    const auto hdot_z = [&](double u, double* slope) {
      const Vec4 w2 = allocate_base(m, Vec3(tau0.x(), tau0.y(), u), base);
      bool sat[4];
      const Vec4 wc = clip_speeds(w2, vehicle.w_min, vehicle.w_max, sat);
      if (slope) {
        Vec4 dw = Vec4::Zero();  // d w_cmd / du of the unclipped rotors (w2 = base -+ kz u ...)
        const double sgn[4] = {-1.0, 1.0, -1.0, 1.0};
        for (int i = 0; i < 4; ++i)
          if (!sat[i] && wc[i] > 0.0) dw[i] = sgn[i] * kz / (2.0 * wc[i]);
        *slope = rotor_momentum(m, dw).z() / tau_m;
      }
      return rotor_momentum(m, Vec4((wc - w) / tau_m)).z();
    };
    const auto g = [&](double u, double* dg) {
      double s = 0.0;
      const double r = u - tau0.z() - hdot_z(u, dg ? &s : nullptr);
      if (dg) *dg = 1.0 - s;
      return r;
    };
    double u = tau0.z(), d = 1.0;
    double r = g(u, &d);
    const double width = std::fabs(r);
    double lo = u - width, hi = u + width;
    const double tol = 1e-14 * (std::fabs(tau0.z()) + tau0.norm() + 1e-12);
    // Round-off floor of g: its hdot_z term sums +-J_R w_i / motor_tau (N m) that cancel at hover,
    // so g is known to ~eps J_R sum|w| / motor_tau, far above the residual tolerance when tau0 is
    // tiny. A Newton step below a few times that (over g' >= 1) is at working precision.
    const double step_floor = 4.0 * std::numeric_limits<double>::epsilon() *
                              (std::fabs(u) + tau0.norm() + m.JR * w.cwiseAbs().sum() / tau_m);
    for (int k = 0; k < 60 && std::fabs(r) > tol; ++k) {
      if (r > 0.0) hi = u; else lo = u;
      double next = u - r / d;
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (next == u) break;
      const bool converged = std::fabs(next - u) <= step_floor;
      u = next;
      if (converged) break;
      r = g(u, &d);
    }
    return u - tau0.z();  // hdot_z = tau_z - tau0_z
  }

  /// Instantaneous motors: h_c = h(w) with w = clip(alloc(tau(h_c))), by fixed-point iteration
  /// from h = 0 until it repeats exactly (at most 8 rounds; the map is a strong contraction, see
  /// the file header), hdot_c = 0.
  void instantaneous(Eval& e, const Vec3& Wb) const {
    const VehicleParams& m = law.model;
    Vec3 h = Vec3::Zero();
    for (int k = 0;; ++k) {
      e.tau_cmd = command_torque(m, e.c, Wb, h, Vec3::Zero());
      e.w2 = allocate_base(m, e.tau_cmd, e.c.base);
      e.w = clip_speeds(e.w2, vehicle.w_min, vehicle.w_max, e.sat);
      if (!e.c.varp || k == 7) break;  // (the torque of a non-VARP law does not depend on h)
      const Vec3 hn = rotor_momentum(m, e.w);
      if (hn == h) break;
      h = hn;
    }
    e.h_c = h;  // the h the torque was computed with
    e.hdot_c = Vec3::Zero();
    e.wdot = Vec4::Zero();
  }

  /// The command that acts at t (IdealLoop::held).
  const Sample& held(const state_type& s, double t) const { return sampled_.held(s, t, sample_fn()); }
  auto sample_fn() const {
    return [this](const state_type& seen, double t) { return sample_at(seen, t); };
  }

  /// The plant eq. (26) with the rotor speeds w and their rates wdot, the drag on v - v_wind
  /// (wind.hpp): every part of the field but the law's reference rates. The continuous and the
  /// held field share it.
  void plant_field(const state_type& s, double t, const Vec4& w, const Vec4& wdot, deriv_type& d) const {
    const Vec3 Wb = s.x.template segment<3>(0), vv = s.x.template segment<3>(6);
    const Vec3 va = wind.air_velocity(vv, t);
    const PlantRates pr = plant_rates(vehicle, s.R, Wb, va, w, wdot, impulse_force(impulses, t));  // eq. (26)
    d.xi = Wb;
    d.x.template segment<3>(0) = pr.Wdot;
    d.x.template segment<3>(3) = vv;
    d.x.template segment<3>(6) = pr.vdot;
    if constexpr (Motors) d.x.template segment<4>(kMotors) = wdot;
  }

  /// The rotor speeds and their rates under the held speeds u.
  void applied(const state_type& s, const Held& u, Vec4& w, Vec4& wdot) const {
    if constexpr (Motors) {
      w = s.x.template segment<4>(kMotors);
      wdot = (u.template head<4>() - w) / vehicle.motor_tau;
    } else {
      w = u.template head<4>();
      wdot = Vec4::Zero();
    }
  }

  StepOutputs held_outputs(const state_type& s, const Sample& k) const {
    const Eval& e = k.e;
    const Vec3 Wb = s.x.template segment<3>(0);
    Vec4 w, wdot;
    applied(s, k.u, w, wdot);
    StepOutputs o;
    o.eta = e.c.eta;
    o.thrust_cmd = e.c.thrust;
    o.thrust_real = rotor_thrust(vehicle, w);
    o.tau_cmd = e.tau_cmd;
    o.w2 = e.w2;
    o.w_alloc = rotor_speeds(e.w2);
    o.w = w;
    for (int i = 0; i < 4; ++i) o.saturated[static_cast<std::size_t>(i)] = e.sat[i];
    o.hdot_torque = e.hdot_c.norm();
    o.net_cmd = e.tau_cmd - e.hdot_c + e.h_c.cross(k.W_seen);  // what the controller intended
    o.net_real = rotor_torque(vehicle, w) - rotor_momentum(vehicle, wdot) + rotor_momentum(vehicle, w).cross(Wb);
    return o;
  }

  mutable CommandMemo<N, Eval> memo_;
  SampledController<Sample> sampled_;  // the sampled controller's discrete state
};

}  // namespace varp
