// The settling floor of the paper's law. The closed forms of settling_floor.hpp (the horizontal
// quartics and the vertical quadratic) are the paper's loop written another way, so every pole
// they give must be an eigenvalue of the finite-difference hover Jacobian; the floor is a
// theorem (no positive gains pass it, a family reaches it); flights, random and optimised, settle
// no sooner than the floor minus its margin.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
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

// ---------------------------------------------------------------------------------------------
// The floor over the search box
// ---------------------------------------------------------------------------------------------

double largest_real(const auto& roots) {
  double a = -INFINITY;
  for (const auto& r : roots) a = std::max(a, r.real());
  return a;
}

TEST(SettlingFloor, NoGainsInTheSearchBoxMakeAHorizontalModeFasterThanTheDragFloor) {
  // A log grid of (C1, mu, C2) over the box: the slowest horizontal mode never decays faster
  // than -Gamma_x / (2 M); the search reaches it (to 1e-9, with mu = d: all four roots at -d/2).
  Config c = with({});
  const FloorBox box = search_box();
  const double floor = drag_floor_rates(c).x();
  const auto at = [](std::pair<double, double> r, int i, int n) {
    return r.first * std::pow(r.second / r.first, static_cast<double>(i) / (n - 1));
  };
  const int n = 17;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        c.gains.C1 = at(box.C1, i, n);
        c.gains.mu = at(box.mu, j, n);
        c.gains.C2 = at(box.C2, k, n);
        ASSERT_GE(largest_real(hover_channel_poles(c).x), floor * (1.0 + 1e-9))
            << "C1 " << c.gains.C1 << " mu " << c.gains.mu << " C2 " << c.gains.C2;
      }
  const BoxFloor best = best_over_box(with({}), box);
  EXPECT_NEAR(best.x.ratio(), 1.0, 1e-9);
  EXPECT_NEAR(best.x.mu, 0.1 / 0.65, 1e-6);  // equality needs mu = d
}

TEST(SettlingFloor, NoPositiveGainsAtAllBeatTheDragFloor) {
  // The theorem of settling_floor.hpp, far outside the box: 4000 gain vectors log-uniform in
  // [1e-3, 1e3]^3 (a fixed seed), each with a slowest horizontal root at or right of -d/2.
  std::mt19937_64 gen(7);
  const auto unit = [&] { return static_cast<double>(gen() >> 11) * 0x1.0p-53; };
  const auto draw = [&] { return std::pow(10.0, -3.0 + 6.0 * unit()); };
  Config c = with({});
  const double floor = drag_floor_rates(c).x();
  for (int i = 0; i < 4000; ++i) {
    c.gains.C1 = draw(), c.gains.mu = draw(), c.gains.C2 = draw();
    ASSERT_GE(largest_real(hover_channel_poles(c).x), floor * (1.0 + 1e-9))
        << "C1 " << c.gains.C1 << " mu " << c.gains.mu << " C2 " << c.gains.C2;
  }
}

TEST(SettlingFloor, AWholeFamilyWithMuEqualToDReachesTheDragFloor) {
  // With mu = d, p(w - d/2) = w^4 + a w^2 + b: every root lies on Re s = -d/2 when a > 0 and
  // 0 < b <= a^2/4, that is C1 > d^2/2 and C1 d^2/4 - d^4/16 < g C2 <= that + (C1 - d^2/2)^2/4.
  const double d = 0.1 / 0.65, g = 9.81;
  for (const double C1 : {1.0, 10.0, 40.0})
    for (const double t : {0.1, 0.5, 0.9}) {
      Config c = with({});
      c.gains.C1 = C1;
      c.gains.mu = d;
      const double lo = C1 * d * d / 4.0 - std::pow(d, 4) / 16.0, width = std::pow(C1 - d * d / 2.0, 2) / 4.0;
      c.gains.C2 = (lo + t * width) / g;
      for (const auto& root : hover_channel_poles(c).x) EXPECT_NEAR(root.real(), -d / 2.0, 1e-9) << C1 << " " << t;
    }
}

TEST(SettlingFloor, WithAFastAttitudeLoopTheSlowPairIsTheDragPairClosedByGC2OverC1) {
  // mu, C1 large: the attitude settles at once and the slow pair is s^2 + d s + g C2 / C1 (the
  // quartic's two small roots): underdamped (real part -d/2) when g C2 / C1 > d^2 / 4, overdamped
  // below, its slower root (-d + sqrt(d^2 - 4 g C2 / C1)) / 2. To 5 %: the attitude poles
  // (|s| = 6.3 1/s) are much faster than the slow pair (|s| < 0.2 1/s), not infinitely fast.
  const double d = 0.1 / 0.65, g = 9.81, C1 = 40.0;
  for (const double k : {0.3, 0.6, 2.0, 4.0}) {  // g C2 / C1 in units of d^2 / 4
    Config c = with({{"gains.C1", "40"}, {"gains.mu", "10"}});
    const double gC2_C1 = k * 0.25 * d * d;
    c.gains.C2 = gC2_C1 * C1 / g;
    const double disc = d * d - 4.0 * gC2_C1;
    const double reduced = disc < 0.0 ? -0.5 * d : 0.5 * (-d + std::sqrt(disc));
    EXPECT_NEAR(largest_real(hover_channel_poles(c).x) / reduced, 1.0, 0.05) << "k " << k;
  }
}

TEST(SettlingFloor, TheVerticalChannelReachesHalfTheDragRateFromCetaDz2Over4g) {
  const Config c = with({});
  const double dz = 0.15 / 0.65, g = 9.81;
  const BoxFloor best = best_over_box(c, search_box());
  EXPECT_NEAR(best.z.abscissa, -0.5 * dz, 1e-12);
  const double from = std::max(dz * dz / (4.0 * g), search_box().Ceta.first);
  EXPECT_DOUBLE_EQ(best.z.Ceta, from);
  Config slow = c;
  slow.gains.Ceta = 0.5 * dz * dz / (4.0 * g);  // overdamped: slower than -dz/2
  EXPECT_GT(largest_real(hover_channel_poles(slow).z), -0.5 * dz + 1e-3);
}

TEST(SettlingFloor, AFlightsFloorIsItsSlowestComponentsLogRatioOverItsRate) {
  const Vec3 rate(-0.1, -0.2, -0.05);
  // x: ln(4 / 0.05) / 0.1 = 43.8; y within the tolerance: nothing; z: ln(1 / 0.05) / 0.05 = 59.9.
  EXPECT_NEAR(channel_settling_floor_s(Vec3(4.0, 0.01, -1.0), rate, 0.05), std::log(20.0) / 0.05, 1e-12);
  EXPECT_NEAR(channel_settling_floor_s(Vec3(-4.0, 0.0, 0.0), rate, 0.05), std::log(80.0) / 0.1, 1e-12);
  EXPECT_EQ(channel_settling_floor_s(Vec3(0.01, -0.02, 0.0), rate, 0.05), 0.0);
  EXPECT_THROW(channel_settling_floor_s(Vec3(4.0, 0.0, 0.0), rate, 0.0), std::invalid_argument);
  EXPECT_THROW(channel_settling_floor_s(Vec3(4.0, 0.0, 0.0), Vec3(0.0, -1.0, -1.0), 0.05), std::invalid_argument);
  // The catalog's horizontal flight: 4 m along x at -Gamma_x / (2 M) = -1/13 per s.
  Config h;
  apply_scenario(h, "horizontal");
  EXPECT_NEAR(flight_settling_floor_s(h), 13.0 * std::log(80.0), 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Flights against the floor
// ---------------------------------------------------------------------------------------------

/// The floor written from its definition: the slowest component, ln(|delta_c| / tol) 2 M / Gamma_c.
double floor_from_definition(const Config& c) {
  const Vec3 target = c.target.list.empty() ? c.target.q : c.target.list.back();
  const Vec3 delta = target - c.init.q;
  double t = 0.0;
  for (int k = 0; k < 3; ++k)
    if (std::fabs(delta[k]) > c.sim.arrive_tol)
      t = std::max(t, std::log(std::fabs(delta[k]) / c.sim.arrive_tol) * 2.0 * c.vehicle.mass / c.vehicle.drag[k]);
  return t;
}

TEST(SettlingFloor, FlightsWithGainsFromAllOverTheBoxSettleNoFasterThanTheFloorMinusItsMargin) {
  // 20 gain vectors log-uniform in the search box (a fixed seed), on a horizontal and a vertical
  // flight of the paper's law: every flight that settles takes at least (1 - margin) x its floor.
  std::mt19937_64 gen(20261217);
  const auto unit = [&] { return static_cast<double>(gen() >> 11) * 0x1.0p-53; };
  const FloorBox box = search_box();
  const auto draw = [&](std::pair<double, double> r) { return r.first * std::pow(r.second / r.first, unit()); };
  int settled = 0;
  for (int i = 0; i < 20; ++i) {
    const double C1 = draw(box.C1), mu = draw(box.mu), C2 = draw(box.C2), Ceta = draw(box.Ceta);
    for (const char* scenario : {"horizontal", "vertical"}) {
      Config c;
      apply_scenario(c, scenario);
      c.gains.C1 = C1, c.gains.mu = mu, c.gains.C2 = C2, c.gains.Ceta = Ceta;
      const Summary s = run_flight(c);
      if (!s.met_target()) continue;
      ++settled;
      EXPECT_GE(*s.time_to_target, (1.0 - kFloorMargin) * floor_from_definition(c))
          << scenario << " C1 " << C1 << " mu " << mu << " C2 " << C2 << " Ceta " << Ceta;
    }
  }
  EXPECT_GE(settled, 10);  // the claim is about flights that settle: enough of them
}

/// The rows of a CSV file as maps from the header's names.
std::vector<std::map<std::string, std::string>> csv_rows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::map<std::string, std::string>> rows;
  std::string line;
  const auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (!l.empty() && l.back() == ',') f.emplace_back();
    return f;
  };
  if (!std::getline(in, line)) return rows;
  const auto header = split(line);
  while (std::getline(in, line)) {
    const auto f = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < f.size(); ++i) row[header[i]] = f[i];
    rows.push_back(row);
  }
  return rows;
}

TEST(SettlingFloor, TheGridFlightsOfResultsSettleNoFasterThanTheFloorMinusItsMargin) {
  // results/stability/floor_grid.csv: the horizontal flight over both gain planes; its floor is
  // 13 ln 80 s (4 m to 5 cm at 1/13 per s).
  const auto rows = csv_rows(std::string(VARP_SOURCE_DIR) + "/results/stability/floor_grid.csv");
  ASSERT_GE(rows.size(), 18u);
  int settled = 0;
  for (const auto& row : rows) {
    if (row.at("time_to_target").empty() || row.at("status") != "ok") continue;
    ++settled;
    EXPECT_GE(std::stod(row.at("time_to_target")), (1.0 - kFloorMargin) * 13.0 * std::log(80.0))
        << row.at("plane") << " " << row.at("x") << " " << row.at("y");
  }
  EXPECT_GE(settled, 9);
}

TEST(SettlingFloor, TheOptimisedFlightsOfResultsSettleNoFasterThanTheirFloorMinusItsMargin) {
  // The committed optimisations of the paper's law (varp reproduce): each flight of the set at the
  // best point against its floor, written from the definition with its catalog scenario; the
  // settling_floor column of best_flights.csv is that floor.
  int checked = 0;
  for (const char* run : {"optimize-ideal", "optimize-rotors"}) {
    const auto rows = csv_rows(std::string(VARP_SOURCE_DIR) + "/results/" + run + "/best_flights.csv");
    ASSERT_FALSE(rows.empty()) << run;
    for (const auto& row : rows) {
      Config c;
      apply_scenario(c, row.at("scenario"));
      const double floor = floor_from_definition(c);
      EXPECT_NEAR(std::stod(row.at("settling_floor")), floor, 1e-9 * floor) << run << " " << row.at("flight");
      if (row.at("time_to_target").empty() || floor == 0.0) continue;
      ++checked;
      EXPECT_GE(std::stod(row.at("time_to_target")), (1.0 - kFloorMargin) * floor) << run << " " << row.at("flight");
    }
  }
  EXPECT_GE(checked, 20);
}

}  // namespace
}  // namespace varp
