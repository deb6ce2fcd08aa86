// What every loop reports about one instant (StepOutputs, the flight monitor records it), the
// memory of the ideal plant's rotor report, and the quadcopter part of a loop's state.
#pragma once

#include <array>

#include "varp/lie/lie_state.hpp"
#include "varp/model/quadcopter.hpp"
#include "varp/model/quadcopter_state.hpp"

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

}  // namespace varp
