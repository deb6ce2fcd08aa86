// The settling floor of the paper's law against the finite-difference hover Jacobian: the closed
// forms of settling_floor.hpp (the horizontal quartics and the vertical quadratic) are the paper's
// loop written another way, so every pole they give must be an eigenvalue of the Jacobian.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "varp/sim/linearize.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/stability/settling_floor.hpp"

namespace varp {
namespace {

using namespace varp::studies;

Config with(const std::vector<std::pair<std::string, std::string>>& params) {
  Config c;
  c.target.q = Vec3(4.0, 0.0, 0.0);
  for (const auto& [k, v] : params) set_param(c, k, v);
  return c;
}

double distance_to_spectrum(const std::complex<double>& p, const Spectrum& s) {
  double d = INFINITY;
  for (const auto& e : s.eigenvalues) d = std::min(d, std::abs(p - e));
  return d;
}

TEST(SettlingFloor, ClosedFormPolesAreEigenvaluesOfTheHoverJacobian) {
  const std::vector<std::vector<std::pair<std::string, std::string>>> cases{
      {},
      {{"gains.l1", "5"}, {"gains.l2", "10"}},  // the relaxation lengths do not enter at hover
      {{"gains.C1", "10"}, {"gains.mu", "2"}, {"gains.C2", "0.1"}, {"gains.l1", "0.2"}},
      {{"gains.C1", "1"}, {"gains.Ceta", "0.5"}, {"vehicle.drag", "0.3,0.2,0.4"}, {"vehicle.mass", "1.1"}},
  };
  for (const auto& params : cases) {
    const Config c = with(params);
    const Spectrum s = spectrum(hover_jacobian(c));
    const HoverChannelPoles p = hover_channel_poles(c);
    for (const auto& pole : p.x) EXPECT_LT(distance_to_spectrum(pole, s), 1e-6) << pole;
    for (const auto& pole : p.y) EXPECT_LT(distance_to_spectrum(pole, s), 1e-6) << pole;
    for (const auto& pole : p.z) EXPECT_LT(distance_to_spectrum(pole, s), 1e-6) << pole;
    EXPECT_NEAR(p.abscissa(), s.abscissa, 1e-6);  // the yaw pair is faster
  }
}

TEST(SettlingFloor, AtThePapersGainsTheSlowPairDecaysAtAboutHalfTheDragRate) {
  // g C2 / C1 = 0.049: the slow pair's real part is within 3 % of -Gamma_x / (2 M).
  const Config c = with({});
  EXPECT_NEAR(drag_floor_abscissa(c), -0.1 / 1.3, 1e-15);
  EXPECT_NEAR(hover_channel_poles(c).abscissa() / drag_floor_abscissa(c), 1.0, 0.03);
}

TEST(SettlingFloor, FloorTimeIsTheLogarithmOfTheDistanceRatioOverTheRate) {
  // 4 m to 5 cm at -Gamma / (2 M) = -1/13 per s: 13 ln 80 = 56.97 s.
  EXPECT_NEAR(settling_floor_s(-1.0 / 13.0, 4.0, 0.05), 13.0 * std::log(80.0), 1e-12);
  EXPECT_THROW(settling_floor_s(0.0, 4.0, 0.05), std::invalid_argument);
  EXPECT_THROW(settling_floor_s(-0.1, 0.05, 4.0), std::invalid_argument);
}

}  // namespace
}  // namespace varp
