// Plants (controller.plant) closing the loop of a control law (laws.hpp): systems of the
// concepts.hpp contract on SO(3) x R^N, one type per (law, plant), nothing virtual in the field.
//
//   IdealLoop<Law>          ideal: the law's thrust and torque act exactly (no rotors). With the
//                           model equal to the vehicle, the VARP laws use their closed forms
//                           (for double-varp this is eq. 68, bit for bit DoubleVarpLoop);
//                           otherwise J Wdot = tau - W x J W, M vdot = f R e_z - M g e_z - Gamma v
//                           + F_ext with the true parameters.
//   On both plants the drag acts on the air-relative velocity v - v_wind(t) (model/wind.hpp).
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
//       right-half-plane zero is the plant's whatever the controller does (docs/plants-and-laws.md).
// The motor states join the Euclidean part: x = [W, q, v, z (law's reference states), w (motors)].
//
// Sampled-data control (controller.rate > 0; set_sampling): the command is computed at the
// sampling instants from the state the controller sees (sensor_noise.hpp) and held between them
// (sampled_controller.hpp, command_sampler.hpp: zero-order hold, delay). The held vector u is
//   ideal:  [f, tau, zdot]   (collective thrust N, body torque N m of eq. 69 with h = hdot = 0,
//                             the law's reference-state rates), kHeld = 4 + K;
//   rotors: [w_cmd, zdot]    (the commanded, clipped rotor speeds rad/s), kHeld = 4 + K;
// and held_field(s, t, u) is the plant under it: on the ideal plant the general rigid-body
// equations with f and tau (eq. 68's closed form belongs to the continuous law), on the rotors
// plant eq. (26) with w = w_cmd (instantaneous motors) or wdot = (w_cmd - w) / motor_tau. The
// continuous path (rate 0) is the code above it, unchanged: a runtime branch, no new loop type.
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
  Wind wind;  // the air the drag acts against (none: still air)

  /// The law's command at a state and its reference rates.
  struct Command {
    LawCommand c;
    VecN<K> zdot;
  };

  static constexpr int kHeld = 4 + K;  // the held command [f, tau, zdot]
  using Held = VecN<kHeld>;
  /// One sample of the sampled controller: the law's command at the seen state, the torque it
  /// asks (eq. 69 with h = hdot = 0: no rotors act) and the held vector.
  struct Sample {
    Command cmd;
    Vec3 tau = Vec3::Zero();
    Held u = Held::Zero();
  };

  void operator()(const state_type& s, double t, deriv_type& d) const {
    if (sampled_.active()) return held_field(s, t, held(s, t).u, d);
    const Vec3 Wb = s.x.template segment<3>(0), vv = s.x.template segment<3>(6);
    const Command& cmd = command(s, t);
    const LawCommand& c = cmd.c;
    const Vec3 F = impulse_force(impulses, t);
    const Vec3 va = wind.air_velocity(vv, t);  // the drag acts on v - v_wind (wind.hpp)
    d.xi = Wb;  // Rdot = R [[W]]
    d.x.template segment<3>(3) = vv;
    if (exact_model && c.varp) {
      d.x.template segment<3>(0) = c.Wdot;                                      // eq. (61)
      d.x.template segment<3>(6) = closed_loop_vdot(vehicle, c.eta, s.R, va, F);  // eq. (61), (71)
    } else {
      rigid_body_rates(s, c.thrust, command_torque(law.model, c, Wb, Vec3::Zero(), Vec3::Zero()), va, F, d);
    }
    if constexpr (K > 0) d.x.template segment<K>(9) = cmd.zdot;
  }

  /// The law's command at (s, t), from the memo when s and the target are those of the last call
  /// (outputs() at an accepted state, then the next step's first stage there).
  const Command& command(const state_type& s, double t) const {
    const Vec3 q_t = targets.current(t);
    if (const Command* hit = memo_.find(s, q_t)) return *hit;
    Command cmd;
    cmd.c = law.command(s.R, s.x.template segment<3>(0), s.x.template segment<3>(3),
                        s.x.template segment<3>(6), detail::extras<K>(s), q_t, &cmd.zdot);
    return memo_.store(s, q_t, cmd);
  }

  double next_event(double t) const {
    return std::min({impulse_next_event(impulses, t), targets.next_event(t), sampled_.next_event(t)});
  }
  /// The target shift (on approach), then, sampled, the hold's update: a sample at t sees the
  /// target that holds from t on, as the continuous law's next evaluation does.
  bool after_step(double t, const state_type& s) {
    bool changed = targets.update(t, s.x.template segment<3>(3));
    changed = sampled_.update(t, s, sample_fn()) || changed;
    return changed;
  }

  /// Sample at `rate` (Hz; 0 = the continuous law) with the command delayed by `delay` (s) and
  /// the sensor noise `noise` (which needs a rate: the continuous law sees the true state).
  void set_sampling(double rate, double delay, const SensorNoise& noise) { sampled_.set(rate, delay, noise); }
  bool sampled() const { return sampled_.active(); }

  /// What a sample at t computes from the state `seen`.
  Sample sample_at(const state_type& seen, double t) const {
    Sample k;
    const Vec3 Wb = seen.x.template segment<3>(0);
    k.cmd.c = law.command(seen.R, Wb, seen.x.template segment<3>(3), seen.x.template segment<3>(6),
                          detail::extras<K>(seen), targets.current(t), &k.cmd.zdot);
    k.tau = command_torque(law.model, k.cmd.c, Wb, Vec3::Zero(), Vec3::Zero());
    k.u[0] = k.cmd.c.thrust;
    k.u.template segment<3>(1) = k.tau;
    if constexpr (K > 0) k.u.template tail<K>() = k.cmd.zdot;
    return k;
  }

  /// The plant under the held command u: J Wdot = tau - W x J W, M vdot = f R e_z - M g e_z -
  /// Gamma (v - v_wind) + F_ext with the true parameters, zdot held.
  void held_field(const state_type& s, double t, const Held& u, deriv_type& d) const {
    const Vec3 Wb = s.x.template segment<3>(0), vv = s.x.template segment<3>(6);
    d.xi = Wb;
    d.x.template segment<3>(3) = vv;
    const Vec3 va = wind.air_velocity(vv, t);  // the drag acts on v - v_wind (wind.hpp)
    rigid_body_rates(s, u[0], u.template segment<3>(1), va, impulse_force(impulses, t), d);
    if constexpr (K > 0) d.x.template segment<K>(9) = u.template tail<K>();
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
  /// eq. (69) (docs/paper-gaps.md: tau_VARP needs beta = [[h]] and betadot, which depend on the rotor speeds
  /// the allocation computes from tau_VARP itself) is resolved over the accepted steps:
  ///  1. h is taken from the rotor speeds allocated at the previous step;
  ///  2. a first allocation without the betadot term gives speeds w0 and h0 = h(w0);
  ///  3. betadot = (h0_k - h0_{k-1}) / (t_k - t_{k-1}) (backward difference, 0 at t0), and the final
  ///     torque tau_VARP = tau0 + betadot is allocated.
  /// Feeding the finite difference of the final speeds back instead is unstable: a yaw torque tau_z
  /// changes -w1+w2-w3+w4 by tau_z / (2 gamma w_ss), so betadot would amplify tau_z by
  /// J_R / (2 gamma w_ss dt) = 12.5 at dt = 0.01 s (docs/assumptions.md, rotor-inertia term).
  /// Sampled: the held command (what acts), with its rotor speeds allocated from the held torque
  /// (h = 0 in that torque, so the algebraic loop above does not arise).
  StepOutputs outputs(const state_type& s, double t, ReportMemory& m) const {
    if (sampled_.active()) return held_outputs(held(s, t));
    const Vec3 Wb = s.x.template segment<3>(0);
    const LawCommand c = command(s, t).c;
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
    // clamp0(o.w2) without its square roots: those of w_alloc where w^2 >= 0, else 0.
    m.h_prev = rotor_momentum(p, (o.w2.array() >= 0.0).select(o.w_alloc, 0.0).matrix());
    m.h0_prev = h0;
    m.t_prev = t;
    m.first = false;
    return o;
  }

 private:
  /// The command that acts at t (sampled_controller.hpp: the first sample is taken at the first
  /// state the loop is asked about).
  const Sample& held(const state_type& s, double t) const { return sampled_.held(s, t, sample_fn()); }
  /// What a sample computes, for sampled_.
  auto sample_fn() const {
    return [this](const state_type& seen, double t) { return sample_at(seen, t); };
  }

  /// The rigid body under the thrust f (N) and the body torque tau (N m) with the true parameters:
  /// J Wdot = tau - W x J W, M vdot = f R e_z - M g e_z - Gamma v_air + F (v_air = v - v_wind).
  /// The continuous loop off the closed form and the held one share it.
  void rigid_body_rates(const state_type& s, double f, const Vec3& tau, const Vec3& va, const Vec3& F,
                        deriv_type& d) const {
    const Vec3 Wb = s.x.template segment<3>(0), J = vehicle.inertia();
    d.x.template segment<3>(0) = (tau - Wb.cross(J.cwiseProduct(Wb))).cwiseQuotient(J);
    d.x.template segment<3>(6) = (f / vehicle.mass) * s.R.col(2) - vehicle.g * Vec3::UnitZ() -
                                 vehicle.drag.cwiseProduct(va) / vehicle.mass + F / vehicle.mass;
  }

  StepOutputs held_outputs(const Sample& k) const {
    StepOutputs o;
    o.eta = k.cmd.c.eta;
    o.thrust_cmd = o.thrust_real = k.cmd.c.thrust;
    o.tau_cmd = k.tau;
    o.w2 = allocate_base(law.model, k.tau, k.cmd.c.base);  // eq. (49)
    o.w_alloc = o.w = rotor_speeds(o.w2);
    const double lo = vehicle.w_min * vehicle.w_min, hi = vehicle.w_max * vehicle.w_max;
    for (int i = 0; i < 4; ++i) o.saturated[static_cast<std::size_t>(i)] = !(o.w2[i] >= lo) || o.w2[i] > hi;
    return o;
  }

  mutable CommandMemo<N, Command> memo_;
  // The sampled controller's discrete state (changed by the first evaluation and by after_step;
  // one thread at a time, like the memo).
  SampledController<Sample> sampled_;
};

}  // namespace varp
