// The double-VARP closed loop on the idealised plant, eq. (68) (eq. 61 with eqs. 63, 65, 67),
// with impulsive disturbances (eq. 71) and target schedules: the system that integrators step.
//
// System contract (integrators/concepts.hpp): operator()(state, t, deriv) evaluates the
// right-trivialised vector field; next_event(t) returns the next time-scheduled discontinuity
// after t; after_step(t, state) applies discrete updates (target shift on approach) and says
// whether the vector field changed.
#pragma once

#include <algorithm>
#include <vector>

#include "varp/model/disturbance.hpp"
#include "varp/control/double_varp.hpp"
#include "varp/model/quadcopter_state.hpp"
#include "varp/model/targets.hpp"
#include "varp/model/vehicle.hpp"

namespace varp {

struct DoubleVarpLoop {
  VehicleParams vehicle;
  Gains gains;
  Tau2Frame tau2_frame = Tau2Frame::world;
  TargetSchedule targets;
  std::vector<Impulse> impulses;

  using state_type = State;
  using deriv_type = StateDot;

  /// eq. (68): Rdot = R chi, chidot = -mu chi + tau1 + tau2, qdot = v, vdot of eq. (61)/(71).
  /// Precondition: R33 > 0 (else vdot is undefined; the flight driver stops before).
  void operator()(const State& s, double t, StateDot& d) const {
    const Vec3 Wb = W(s);
    const Vec3 eps = targets.current(t) - q(s);  // eq. (62)
    const double eta = throttle(gains, eps);     // eq. (63)
    const VarpTorques tq = varp_torques(gains, s.R, Wb, eps, tau2_frame);
    d.xi = Wb;                                        // Rdot = R [[W]]
    d.x.segment<3>(0) = tq.Wdot;                      // eq. (61)
    d.x.segment<3>(3) = v(s);                         // qdot = v
    d.x.segment<3>(6) = closed_loop_vdot(vehicle, eta, s.R, v(s), impulse_force(impulses, t));
  }

  double next_event(double t) const {
    return std::min(impulse_next_event(impulses, t), targets.next_event(t));
  }

  bool after_step(double t, const State& s) { return targets.update(t, q(s)); }
};

}  // namespace varp
