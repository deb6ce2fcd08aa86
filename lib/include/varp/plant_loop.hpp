// Plants (controller.plant) closing the loop of a control law (laws.hpp): systems of the
// stepper.hpp contract on SO(3) x R^N, one type per (law, plant), nothing virtual in the field.
//
//   IdealLoop<Law>          ideal: the law's thrust and torque act exactly (no rotors). With the
//                           model equal to the vehicle, the VARP laws use their closed forms
//                           (for double-varp this is eq. 68, bit for bit DoubleVarpLoop);
//                           otherwise J Wdot = tau - W x J W, M vdot = f R e_z - M g e_z - Gamma v
//                           + F_ext with the true parameters.
//   RotorLoop<Law, false>   rotors, instantaneous motors (vehicle.motor_tau = 0);
//   RotorLoop<Law, true>    rotors, first-order motors wdot = (w_cmd - w) / motor_tau.
//
// The rotors plant: the allocation (eq. 49, allocate_base) turns the law's torque and thrust into
// squared speeds (with the model's b, r, gamma), the speeds are clipped to the true band
// [w_min, w_max] (w^2 < 0 -> w_min, clip_speeds), and the full plant eq. (26) (plant_rates) runs
// on the true parameters with beta, betadot from the actual rotor speeds. The rotor-momentum
// terms of eq. (69) in the VARP laws' torque use the controller's estimates h_c, hdot_c:
//   instantaneous motors: the applied speeds are a function of the torque, which depends on h:
//     h_c is the fixed point h = h(clip(alloc(tau(h)))) (iterated from h = 0; the map is a strong
//     contraction: h enters tau only through -h x W, which moves the rotor yaw sum
//     -w1+w2-w3+w4 at second order), and hdot_c = 0 in the controller and 0 in the plant
//     (speeds that follow the command instantly have no finite rate to take).
//   first-order motors: h_c from the motor states (exact, a state function); the plant's betadot
//     is the exact motor rate wdot = (clip(alloc(tau_cmd)) - w) / motor_tau. hdot_c depends on
//     vehicle.rotor_spin (RotorSpin, vehicle.hpp):
//     physical: hdot_c is the plant's betadot itself, the consistent root of
//       tau_z = tau0_z + hdot_z(w_cmd(tau_z)) (consistent_hdot), which exists and is unique
//       (slope >= 1), so eq. (69)'s hdot term is exact;
//     paper (eq. 26 as written): that equation's slope 1 - (J_R / motor_tau) sum_i 1/(8 gamma w_i)
//       is -1.5 at hover for motor_tau = 0.05 s and changes sign where rotors clip (no unique
//       root), and its root inverts the yaw channel's zero at 1 / (J_R sum_i 1/(8 gamma w_i))
//       = 8 rad/s, which lies in the right half-plane with these signs (the rotor speeds would
//       diverge). The controller then leaves the reaction torque out: hdot_c = 0 (h_c is still
//       exact). The alternative of the idealised report (the rate of a first allocation made
//       without hdot) multiplies the yaw motor pole by 1 + J_R sum_i 1/(8 gamma w_i) / motor_tau
//       (3.5 at 0.05 s, 126 at 1 ms): a stiff loop for small motor_tau, and no cure, since the
//       right-half-plane zero is the plant's whatever the controller does (README "Rotors plant").
// The motor states join the Euclidean part: x = [W, q, v, z (law's reference states), w (motors)].
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "varp/allocation.hpp"
#include "varp/disturbance.hpp"
#include "varp/double_varp.hpp"
#include "varp/laws.hpp"
#include "varp/plant.hpp"
#include "varp/state.hpp"
#include "varp/targets.hpp"
#include "varp/vehicle.hpp"

namespace varp {

/// The physical outputs at one instant, as the flight monitor records them.
struct StepOutputs {
  double eta = 1.0;          // throttle (thrust = eta M g / R33)
  double thrust_cmd = 0.0;   // collective thrust the law asks (N)
  double thrust_real = 0.0;  // collective thrust the rotors produce (N)
  Vec3 tau_cmd = Vec3::Zero();  // rotor torque the law asks, eq. (69) (N m), body frame
  // Torque balance on the body (J Wdot + W x J W = net): what the controller intended the rotors
  // to produce, tau_cmd - hdot_c + h_c x W, and what they produce, tau(w) - hdot + h x W (N m).
  Vec3 net_cmd = Vec3::Zero(), net_real = Vec3::Zero();
  Vec4 w2 = Vec4::Zero();       // allocated squared speeds (the command) ((rad/s)^2)
  Vec4 w_alloc = Vec4::Zero();  // their square roots (rad/s), NaN where w^2 < 0
  Vec4 w = Vec4::Zero();        // rotor speeds (rad/s): applied (rotors), = w_alloc (ideal)
  std::array<bool, 4> saturated{};  // rotor i clipped to the band (ideal plant: would be)
  double hdot_torque = 0.0;         // |hdot_c|, the rotor-inertia term of eq. (69) (N m)
};

/// History of the idealised plant's rotor report (the algebraic loop of eq. 69 resolved over
/// steps, FlightMonitor in studies/flight.cpp): unused by the rotors plant.
struct ReportMemory {
  bool first = true;
  Vec3 h_prev = Vec3::Zero(), h0_prev = Vec3::Zero();
  double t_prev = 0.0;
};

/// The quadcopter part of any loop's state: R and x = [W, q, v].
template <int N>
State physical_state(const LieState<N>& s) {
  State p;
  p.R = s.R;
  p.x = s.x.template head<9>();
  return p;
}

namespace detail {
template <int K, int N>
VecN<K> extras(const LieState<N>& s) {
  if constexpr (K > 0)
    return s.x.template segment<K>(9);
  else
    return VecN<K>();
}
}  // namespace detail

template <class Law>
struct IdealLoop {
  static constexpr int K = Law::kExtra;
  static constexpr int N = 9 + K;
  static constexpr bool kNeedsUpright = Law::kNeedsUpright;
  using state_type = LieState<N>;
  using deriv_type = LieTangent<N>;

  VehicleParams vehicle;     // the true parameters
  Law law;                   // with its model parameters
  bool exact_model = true;   // law.model == vehicle: the VARP laws' closed forms (eq. 68)
  TargetSchedule targets;
  std::vector<Impulse> impulses;

  void operator()(const state_type& s, double t, deriv_type& d) const {
    const Vec3 Wb = s.x.template segment<3>(0), qv = s.x.template segment<3>(3),
               vv = s.x.template segment<3>(6);
    VecN<K> zdot;
    const LawCommand c = law.command(s.R, Wb, qv, vv, detail::extras<K>(s), targets.current(t), &zdot);
    const Vec3 F = impulse_force(impulses, t);
    d.xi = Wb;  // Rdot = R [[W]]
    d.x.template segment<3>(3) = vv;
    if (exact_model && c.varp) {
      d.x.template segment<3>(0) = c.Wdot;                                      // eq. (61)
      d.x.template segment<3>(6) = closed_loop_vdot(vehicle, c.eta, s.R, vv, F);  // eq. (61), (71)
    } else {
      const Vec3 J = vehicle.inertia();
      const Vec3 tau = command_torque(law.model, c, Wb, Vec3::Zero(), Vec3::Zero());
      d.x.template segment<3>(0) = (tau - Wb.cross(J.cwiseProduct(Wb))).cwiseQuotient(J);
      d.x.template segment<3>(6) = (c.thrust / vehicle.mass) * s.R.col(2) - vehicle.g * Vec3::UnitZ() -
                                   vehicle.drag.cwiseProduct(vv) / vehicle.mass + F / vehicle.mass;
    }
    if constexpr (K > 0) d.x.template segment<K>(9) = zdot;
  }

  double next_event(double t) const {
    return std::min(impulse_next_event(impulses, t), targets.next_event(t));
  }
  bool after_step(double t, const state_type& s) {
    return targets.update(t, s.x.template segment<3>(3));
  }

  state_type initial(const State& s0) const {
    state_type s;
    s.R = s0.R;
    s.x.template head<9>() = s0.x;
    if constexpr (K > 0) s.x.template segment<K>(9) = law.initial_extras(W(s0));
    return s;
  }
  std::string invalid_reason(const state_type& s) const {
    return law.invalid_reason(detail::extras<K>(s));
  }

  /// The rotor speeds the ideal plant would need (a report: they do not act). The algebraic loop of
  /// eq. (69) (NOTES.md: tau_VARP needs beta = [[h]] and betadot, which depend on the rotor speeds
  /// the allocation computes from tau_VARP itself) is resolved over the accepted steps:
  ///  1. h is taken from the rotor speeds allocated at the previous step;
  ///  2. a first allocation without the betadot term gives speeds w0 and h0 = h(w0);
  ///  3. betadot = (h0_k - h0_{k-1}) / (t_k - t_{k-1}) (backward difference, 0 at t0), and the final
  ///     torque tau_VARP = tau0 + betadot is allocated.
  /// Feeding the finite difference of the final speeds back instead is unstable: a yaw torque tau_z
  /// changes -w1+w2-w3+w4 by tau_z / (2 gamma w_ss), so betadot would amplify tau_z by
  /// J_R / (2 gamma w_ss dt) = 12.5 at dt = 0.01 s (README "Assumptions", rotor-inertia term).
  StepOutputs outputs(const state_type& s, double t, ReportMemory& m) const {
    const Vec3 Wb = s.x.template segment<3>(0);
    const LawCommand c = law.command(s.R, Wb, s.x.template segment<3>(3), s.x.template segment<3>(6),
                                     detail::extras<K>(s), targets.current(t));
    const VehicleParams& p = law.model;
    const auto clamp0 = [](const Vec4& w2) -> Vec4 { return w2.cwiseMax(0.0).cwiseSqrt(); };
    StepOutputs o;
    o.eta = c.eta;
    o.thrust_cmd = o.thrust_real = c.thrust;
    if (m.first) m.h_prev = Vec3::Zero();
    const Vec3 tau0 = command_torque(p, c, Wb, m.h_prev, Vec3::Zero());  // eq. (69), betadot = 0
    const Vec3 h0 = rotor_momentum(p, clamp0(allocate_base(p, tau0, c.base)));
    const Vec3 hdot = (m.first || !c.varp) ? Vec3::Zero() : Vec3((h0 - m.h0_prev) / (t - m.t_prev));
    o.tau_cmd = tau0 + hdot;                                              // eq. (69)
    o.w2 = allocate_base(p, o.tau_cmd, c.base);                            // eq. (49)
    o.w_alloc = o.w = rotor_speeds(o.w2);
    const double lo = vehicle.w_min * vehicle.w_min, hi = vehicle.w_max * vehicle.w_max;
    for (int i = 0; i < 4; ++i) o.saturated[static_cast<std::size_t>(i)] = !(o.w2[i] >= lo) || o.w2[i] > hi;
    o.hdot_torque = hdot.norm();
    // The ideal plant applies the law's command exactly: no torque or thrust error (net_cmd and
    // net_real are left 0).
    m.h_prev = rotor_momentum(p, clamp0(o.w2));
    m.h0_prev = h0;
    m.t_prev = t;
    m.first = false;
    return o;
  }
};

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

  Eval evaluate(const state_type& s, double t) const {
    Eval e;
    const Vec3 Wb = s.x.template segment<3>(0);
    e.c = law.command(s.R, Wb, s.x.template segment<3>(3), s.x.template segment<3>(6),
                      detail::extras<K>(s), targets.current(t), &e.zdot);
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
    const Eval e = evaluate(s, t);
    const Vec3 Wb = s.x.template segment<3>(0), vv = s.x.template segment<3>(6);
    const PlantRates pr = plant_rates(vehicle, s.R, Wb, vv, e.w, e.wdot, impulse_force(impulses, t));  // eq. (26)
    d.xi = Wb;
    d.x.template segment<3>(0) = pr.Wdot;
    d.x.template segment<3>(3) = vv;
    d.x.template segment<3>(6) = pr.vdot;
    if constexpr (K > 0) d.x.template segment<K>(9) = e.zdot;
    if constexpr (Motors) d.x.template segment<4>(kMotors) = e.wdot;
  }

  double next_event(double t) const {
    return std::min(impulse_next_event(impulses, t), targets.next_event(t));
  }
  bool after_step(double t, const state_type& s) {
    return targets.update(t, s.x.template segment<3>(3));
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

  StepOutputs outputs(const state_type& s, double t, ReportMemory&) const {
    const Eval e = evaluate(s, t);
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
};

}  // namespace varp
