// The drag-limited settling floor of the paper's law. Eq. (68) has no velocity feedback in the
// position channel: linearised at hover, each horizontal channel i (x, y) of the double-VARP loop
// is the quartic
//   p(s) = (s^2 + d_i s)(s^2 + mu s + C1) + g C2 = 0,   d_i = Gamma_i / M,
// (translation damped by the drag alone, the attitude loop of eq. 65 in series, the steering of
// eq. 67 closing it), and the vertical channel the quadratic of the throttle (eq. 63)
//   s^2 + d_z s + g C_eta = 0,
// whose roots sum to -d_z: its real part is at best -d_z / 2, reached for C_eta >= d_z^2 / (4 g).
// The floor is a theorem for the horizontal channels too, for every positive gain: with
// s = w - d_i / 2, p's coefficient of w^3 is mu - d_i and that of w is -(mu - d_i) d_i^2 / 4. They
// are never both positive, so p(w - d_i/2) is not Hurwitz (a polynomial with every root in the
// open left half-plane has positive coefficients) and some root has Re s >= -d_i / 2. Equality
// needs mu = d_i; then a whole family of (C1, C2) reaches it. The gains only move speed between
// the two pairs (the roots sum to -(mu + d_i)). A flight from d0 to within tol then takes about
// ln(d0 / tol) / (d_i / 2) at least: a linear estimate, since the flight starts far from hover.
// Checked against the finite-difference hover Jacobian (tests/studies/settling_floor_test.cpp).
#pragma once

#include <array>
#include <complex>
#include <utility>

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
/// channel, the floor no gains pass (the theorem of the header).
double drag_floor_abscissa(const Config& cfg);

/// ln(d0 / tol) / |abscissa| (s): the time a mode decaying at `abscissa` takes from d0 to tol.
/// Throws std::invalid_argument unless abscissa < 0 and 0 < tol < d0.
double settling_floor_s(double abscissa, double d0, double tol);

/// The slowest real part of each channel's poles (x, y, z): the rate at which that component of
/// the position error decays near hover.
Vec3 channel_abscissae(const HoverChannelPoles& p);

/// -Gamma_c / (2 M) for c = x, y, z: the rate drag alone gives each channel.
Vec3 drag_floor_rates(const Config& cfg);

/// The linear settling estimate of a flight whose error to its final target starts at delta: the
/// slowest component, max over c with |delta_c| > tol of ln(|delta_c| / tol) / |rate_c| (a
/// component within tol contributes 0; the distance is within tol only once every component is).
/// Throws std::invalid_argument unless tol > 0 and every rate of such a component is negative.
double channel_settling_floor_s(const Vec3& delta, const Vec3& rate, double tol);

/// The settling floor of cfg's flight: channel_settling_floor_s of (final target - init.q) at the
/// drag floor rates and sim.arrive_tol. Impulses, target shifts and initial velocities are not in
/// it: a floor of the distance the flight must cover, not a prediction of its settling time.
double flight_settling_floor_s(const Config& cfg);

/// How much earlier than its floor a flight of the paper's law may settle: it is a linear estimate
/// of the envelope. The slow horizontal pair is underdamped at the gains a search picks (its half
/// period is about 30 s at the optimum in results/), so the distance can enter the tolerance ball
/// between two peaks, before the envelope does. Over the flights of results/stability/
/// floor_grid.csv, 300 Latin-hypercube gain vectors of the search box on horizontal, vertical and
/// above, and every optimised flight, the smallest ratio of settling time to floor was 0.80
/// (docs/studies/stability.md): the claim tested is time_to_target >= (1 - kFloorMargin) x floor.
inline constexpr double kFloorMargin = 0.25;

/// The gain box over which the floor is sought: the search bounds of the registry (the box of
/// `varp optimize`) for C1, mu, C2 (horizontal channels) and C_eta (vertical).
struct FloorBox {
  std::pair<double, double> C1, mu, C2, Ceta;
};
FloorBox search_box();

/// The fastest slow mode of one channel over the box, and the gains that give it.
struct ChannelBest {
  double abscissa = 0.0;    // the best (most negative) slowest real part (1/s)
  double drag_floor = 0.0;  // -Gamma_c / (2 M)
  double fast = 0.0;        // horizontal: the smallest real part of the four roots at the best gains
  double C1 = 0.0, mu = 0.0, C2 = 0.0;  // horizontal channels
  double Ceta = 0.0;                    // vertical: the smallest C_eta that reaches it
  /// abscissa / drag_floor: 1 at the drag floor, below 1 slower (never above 1: the theorem).
  double ratio() const { return abscissa / drag_floor; }
};
struct BoxFloor {
  ChannelBest x, y, z;
};

/// The best abscissa of each channel over `box`, with cfg's vehicle: horizontal channels by a
/// log-spaced grid of (C1, mu, C2) refined by a compass search in log coordinates (deterministic;
/// one point of the family that reaches the floor, mu = d_i); the vertical one in closed form
/// (-d_z / 2 for every C_eta >= d_z^2 / (4 g) in the box).
BoxFloor best_over_box(const Config& cfg, const FloorBox& box, int grid_points = 41);

}  // namespace varp::studies
