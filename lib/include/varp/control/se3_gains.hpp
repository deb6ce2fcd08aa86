// The gains of the geometric SE(3) controller (geometric_se3.hpp), apart from its equations, so
// that code which only stores or prints them does not compile the law.
#pragma once

namespace varp {

/// Gains of the geometric controller, scaled to this vehicle (Table 1) by closed-loop natural
/// frequencies: the linearised position loop is m xdd = -kx x - kv xdot, the attitude loop
/// J thetadd = -kR theta - kW thetad. Defaults: position w_x = 1 rad/s critically damped
/// (kx = m w_x^2, kv = 2 m w_x), so a 4 m step asks 4 m/s^2 (22 deg tilt) at most, well inside the
/// rotor band's thrust-to-weight 2.45; attitude w_R = 10 rad/s critically damped about x and y
/// (kR = Jx w_R^2, kW = 2 Jx w_R; about z, with Jz: 7.6 rad/s, damping ratio 0.76), ten times the
/// position loop, as in Lee et al.'s example (kR/J ~ 107 1/s^2 there).
struct Se3Gains {
  double kx = 0.65;  // position gain (N/m): 0.650 kg x (1 rad/s)^2
  double kv = 1.3;   // velocity gain (N s/m): 2 x 0.650 kg x 1 rad/s
  double kR = 0.75;  // attitude gain (N m/rad): 7.5e-3 kg m^2 x (10 rad/s)^2
  double kW = 0.15;  // angular-velocity gain (N m s/rad): 2 x 7.5e-3 kg m^2 x 10 rad/s
};

}  // namespace varp
