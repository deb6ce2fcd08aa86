// The gains of the double-VARP laws (eqs. 61, 63, 65, 67) and the frame of tau_2: the data a
// configuration holds, apart from the law's equations (double_varp.hpp), so that code which only
// stores or prints gains does not compile the law.
#pragma once

namespace varp {

/// Frame of the positional pseudo-torque tau_2 (docs/paper-gaps.md): `world` is eq. (67) as printed
/// (a world-frame cross product added to a body-frame chidot); `body` is the frame-consistent
/// R^T [[(R e_z) x eps]] R = [[e_z x (R^T eps)]]. They agree only at R = I.
enum class Tau2Frame { world, body };

/// Gains of eqs. (63), (65), (67), (61). The paper's were lost (docs/paper-gaps.md). Defaults: the catalog's
/// gain set 1, found by a grid search over (C1, mu, C2, l2, Ceta) for which every catalog flight and
/// 20 random-initial-condition flights settle with rotor speeds inside the band, choosing a
/// moderate point of the feasible set (docs/paper-gaps.md). The softer set used to check the paper's hover data is C1 = 2,
/// C2 = 0.005 (other values equal).
struct Gains {
  double C1 = 4.0;     // attitude attraction (1/s^2), eq. (65)
  double l1 = 1.0;     // attitude Gaussian width (rad^2), eq. (65)
  double C2 = 0.02;    // positional steering (1/(m s^2)), eq. (67)
  double l2 = 50.0;    // positional Gaussian width (m^2), eq. (67)
  double Ceta = 0.1;   // throttle sensitivity (1/m), eq. (63)
  double mu = 0.5;     // angular friction (1/s), eq. (61)
  // Extensions (controller.law, laws.hpp); the paper's law uses neither.
  // double-varp-damped: velocity term of the positional potential's steering vector eps - kv v
  // (s). Default 4 s: at hover with Gamma = 0 and the other defaults the linearised horizontal
  // channel s^4 + mu s^3 + C1 s^2 + C2 g kv s + C2 g is Hurwitz for kv in (0.13, 10) s, its
  // abscissa is about -0.10 (+0.003 at kv = 0, the paper's law), and the vertical channel
  // s^2 + g Ceta kv s + g Ceta is overdamped (abscissa -0.27); see docs/plants-and-laws.md.
  double kv = 4.0;
  // so3-varp-full: error feedback gain kappa of eq. (35)-(36) (1/s^2). Eq. (36) feeds back the
  // attitude error only: the drone's error to its reference obeys e'' = -kappa e (undamped, at
  // sqrt(kappa) rad/s) wherever the drone cannot follow the reference exactly, and a motor lag tau
  // makes it grow at about kappa tau / 2. Default 1: a weak pull (1 rad/s) that keeps the drift of
  // kappa = 0 bounded while that growth stays small (docs/plants-and-laws.md).
  double kappa = 1.0;
};

}  // namespace varp
