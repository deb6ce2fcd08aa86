// The drag-limited settling floor of the paper's law. Eq. (68) has no velocity feedback in the
// position channel: linearised at hover, each horizontal channel i (x, y) of the double-VARP loop
// is the quartic
//   (s^2 + d_i s)(s^2 + mu s + C1) + g C2 = 0,   d_i = Gamma_i / M,
// (translation damped by the drag alone, the attitude loop of eq. 65 in series, the steering of
// eq. 67 closing it), and the vertical channel the quadratic of the throttle (eq. 63)
//   s^2 + d_z s + g C_eta = 0,
// whose real part is -d_z / 2 for every underdamped C_eta. The quartic's roots sum to -(mu + d_i):
// the gains trade speed between its two pairs, and for small g C2 / C1 the slow pair's real part
// is at best about -d_i / 2. A flight from d0 to within tol then takes at least about
// ln(d0 / tol) / |abscissa| (a linear estimate: the flight starts far from hover).
// Checked against the finite-difference hover Jacobian (tests/studies/settling_floor_test.cpp).
#pragma once

#include <array>
#include <complex>

#include "varp/sim/config.hpp"

namespace varp::studies {

/// The closed-form hover poles of the paper's law (double-varp) with cfg's gains and vehicle:
/// the x and y quartics' four roots each, then the vertical quadratic's two.
struct HoverChannelPoles {
  std::array<std::complex<double>, 4> x, y;
  std::array<std::complex<double>, 2> z;
  /// The largest real part of all ten: the slowest mode's decay rate (negative when stable).
  double abscissa() const;
};
HoverChannelPoles hover_channel_poles(const Config& cfg);

/// max_i -Gamma_i / (2 M): the decay rate that drag alone gives the slowest translational
/// channel, the floor the gains approach but do not pass (approximately: see the header).
double drag_floor_abscissa(const Config& cfg);

/// ln(d0 / tol) / |abscissa| (s): the time a mode decaying at `abscissa` takes from d0 to tol.
/// Throws std::invalid_argument unless abscissa < 0 and 0 < tol < d0.
double settling_floor_s(double abscissa, double d0, double tol);

}  // namespace varp::studies
