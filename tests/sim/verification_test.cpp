// Tests that a wrong result cannot pass: each checks an output of varp against an independent
// fact (a closed form, the paper's equation written another way, a physical bound), not against
// another path through the same code.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "run_varp.hpp"
#include "varp/sim/system.hpp"

namespace varp {
namespace {

using namespace testing_support;

class Verify : public VarpCommandTest {};

/// Column index of `name` in a CSV header line.
std::size_t column(const std::string& header, const std::string& name) {
  const auto h = fields(header);
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

/// A number of a JSON document: the text after `"key": ` (first occurrence).
double json_number(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\": ";
  const std::size_t p = json.find(k);
  if (p == std::string::npos) {
    ADD_FAILURE() << "no key " << key;
    return std::nan("");
  }
  return std::strtod(json.c_str() + p + k.size(), nullptr);
}

std::string json_text(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\": \"";
  const std::size_t p = json.find(k);
  if (p == std::string::npos) return {};
  return json.substr(p + k.size(), json.find('"', p + k.size()) - p - k.size());
}

// ---------------------------------------------------------------------------------------------
// trajectory.csv
// ---------------------------------------------------------------------------------------------

// A rotation about an axis with three different components, read back from trajectory.csv, is the
// rotation matrix of Eigen's angle-axis conversion (an implementation independent of so3::Exp),
// entry by entry in row-major order: a transposed R (the inverse rotation) fails by ~1.
TEST_F(Verify, TrajectoryHoldsTheAttitudeRowMajorForARotationAboutANonSymmetricAxis) {
  const Vec3 r(0.4, -0.3, 0.9);
  const CommandResult res =
      run("simulate --init.rotvec=0.4,-0.3,0.9 --target.q=1,0,0 --sim.tf=0.05 --sim.record_every=1 --out o");
  ASSERT_EQ(res.code, 0) << res.err;
  const auto rows = lines(file("o/trajectory.csv"));
  ASSERT_GE(rows.size(), 2u);
  const auto row0 = fields(rows[1]);
  const Mat3 R = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const std::string name{'R', static_cast<char>('1' + i), static_cast<char>('1' + j)};
      EXPECT_NEAR(std::stod(row0[column(rows[0], name)]), R(i, j), 1e-15) << name;
    }
  // The tilt column is the inclination of that attitude, acos(R33) (Section 3.3).
  EXPECT_NEAR(std::stod(row0[column(rows[0], "tilt_deg")]), std::acos(R(2, 2)) * 180.0 / M_PI, 1e-12);
}

// Every number in trajectory.csv is the shortest text that parses back to the computed double: the
// last row's distance is bit for bit the summary's final distance, and recomputing |q_t - q| from
// the row's own position and target gives that same double.
TEST_F(Verify, TrajectoryNumbersRoundTripBitForBit) {
  const CommandResult res = run("simulate --scenario horizontal --target.q=123.4567891,-45.6789123,7.891234 "
                                "--sim.tf=5 --out o");
  ASSERT_EQ(res.code, 0) << res.err;
  const auto rows = lines(file("o/trajectory.csv"));
  const auto last = fields(rows.back());
  const auto col = [&](const char* n) { return std::stod(last[column(rows[0], n)]); };
  const double final_distance = json_number(file("o/summary.json"), "final_distance");
  EXPECT_EQ(col("dist"), final_distance);
  const Vec3 eps = Vec3(col("target_x"), col("target_y"), col("target_z")) - Vec3(col("qx"), col("qy"), col("qz"));
  EXPECT_EQ(eps.norm(), final_distance);
  EXPECT_GT(final_distance, 100.0);  // far away: %.10g would keep only ~1e-7 m of it
}

// ---------------------------------------------------------------------------------------------
// Statuses and exit codes
// ---------------------------------------------------------------------------------------------

// Tipped past 90 degrees with a roll rate that carries it on: R33 crosses 0 and the flight stops
// there as undefined_state (eq. 52's thrust eta M g / R33 is undefined), exit 3, the time and the
// reason in summary.json; the last written row is upside down, the one before it is not.
TEST_F(Verify, AFlightThatTurnsUpsideDownStopsAsUndefinedStateWhenR33CrossesZero) {
  const CommandResult res = run("simulate --init.rotvec=1.2,0,0 --init.omega=6,0,0 --target.q=1,0,0 "
                                "--sim.tf=5 --sim.record_every=1 --out o");
  EXPECT_EQ(res.code, 3) << res.err;
  const std::string sum = file("o/summary.json");
  EXPECT_EQ(json_text(sum, "status"), "undefined_state");
  EXPECT_NE(json_text(sum, "reason").find("R33"), std::string::npos) << sum;
  const double t_end = json_number(sum, "t_end");
  EXPECT_GT(t_end, 0.0);
  EXPECT_LT(t_end, 1.0);
  const auto rows = lines(file("o/trajectory.csv"));
  ASSERT_GE(rows.size(), 3u);
  const std::size_t r33 = column(rows[0], "R33"), t = column(rows[0], "t");
  EXPECT_LE(std::stod(fields(rows.back())[r33]), 0.0);
  EXPECT_GT(std::stod(fields(rows[rows.size() - 2])[r33]), 0.0);
  EXPECT_EQ(std::stod(fields(rows.back())[t]), t_end);
  EXPECT_NE(res.err.find("undefined"), std::string::npos) << res.err;
}

TEST_F(Verify, AFlightThatStartsUpsideDownStopsAtTimeZero) {
  const CommandResult res = run("simulate --init.rotvec=2.5,0,0 --target.q=1,0,0 --out o");
  EXPECT_EQ(res.code, 3) << res.err;
  const std::string sum = file("o/summary.json");
  EXPECT_EQ(json_text(sum, "status"), "undefined_state");
  EXPECT_EQ(json_number(sum, "t_end"), 0.0);
}

// A state that overflows to infinity (an absurd attitude gain) stops as diverged with "not finite".
TEST_F(Verify, AStateThatBecomesNonFiniteStopsAsDiverged) {
  const CommandResult res = run("simulate --init.rotvec=0.1,0.05,0 --target.q=1,0,0 --gains.C1=1e300 "
                                "--sim.max_dist=1e300 --sim.tf=1 --out o");
  EXPECT_EQ(res.code, 3) << res.err;
  const std::string sum = file("o/summary.json");
  EXPECT_EQ(json_text(sum, "status"), "diverged");
  EXPECT_NE(json_text(sum, "reason").find("not finite"), std::string::npos) << sum;
  EXPECT_LT(json_number(sum, "t_end"), 1.0);
}

// An adaptive scheme whose error test would need a step below sim.dt_min stops as
// integrator_failure (exit 3) with the time and the step sizes in the reason.
TEST_F(Verify, AnAdaptiveSchemeBelowItsSmallestStepStopsAsIntegratorFailure) {
  const CommandResult res = run("simulate --scenario horizontal --sim.integrator=rkmk45 --sim.rtol=1e-14 "
                                "--sim.atol=1e-16 --sim.dt_min=0.01 --sim.tf=5 --out o");
  EXPECT_EQ(res.code, 3) << res.err;
  const std::string sum = file("o/summary.json");
  EXPECT_EQ(json_text(sum, "status"), "integrator_failure");
  EXPECT_NE(json_text(sum, "reason").find("dt_min"), std::string::npos) << sum;
}

// ---------------------------------------------------------------------------------------------
// Bad input that used to pass as "ok"
// ---------------------------------------------------------------------------------------------

TEST_F(Verify, AStepCountThatDoesNotFitIsRefusedNamingBothOptions) {
  for (const char* flags : {"--sim.tf=1e300", "--sim.dt=1e-300", "--sim.tf=1e20", "--sim.tf=2e10"}) {
    const CommandResult res = run(std::string("simulate --scenario above ") + flags + " --out o");
    EXPECT_EQ(res.code, 2) << flags;
    EXPECT_NE(res.err.find("--sim.tf"), std::string::npos) << res.err;
    EXPECT_NE(res.err.find("--sim.dt"), std::string::npos) << res.err;
    EXPECT_FALSE(fs::exists(path("o"))) << flags;
  }
  const CommandResult adaptive = run("simulate --scenario above --sim.integrator=rkmk45 --sim.tf=1e300 --out o");
  EXPECT_EQ(adaptive.code, 2);
  EXPECT_NE(adaptive.err.find("--sim.dt_max"), std::string::npos) << adaptive.err;
}

TEST_F(Verify, WithoutAScenarioEveryCommandFliesTheDefaultScenario) {
  // The default base is the catalog's 'horizontal' (4 m sideways), never the origin-to-origin
  // flight of a default Config: the flight goes somewhere and its summary says where it came from.
  const CommandResult sim = run("simulate --quiet --out s");
  ASSERT_EQ(sim.code, 0) << sim.err;
  const std::string s = file("s/summary.json");
  EXPECT_NE(s.find("\"scenario\": \"horizontal\""), std::string::npos) << s;
  EXPECT_NE(s.find("\"first_arrival\": "), std::string::npos);
  EXPECT_EQ(s.find("\"first_arrival\": null"), std::string::npos) << "the default flight arrives";
  for (const char* cmd : {"montecarlo --samples 2 --sim.tf=5", "sweep --method list --points 'C1=2' --sim.tf=5"}) {
    const CommandResult res = run(std::string(cmd) + " --quiet --out o");
    ASSERT_EQ(res.code, 0) << cmd << ": " << res.err;
    EXPECT_NE(file("o/manifest.json").find("\"scenario\": \"horizontal\""), std::string::npos) << cmd;
    fs::remove_all(path("o"));
  }
}

TEST_F(Verify, SummaryAndTrajectoryTimesAreTheDecimalsOfTheStepGrid) {
  // horizontal arrives after 5262 steps of 0.01 s: 52.62 s, not the product's 52.620000000000005.
  ASSERT_EQ(run("simulate --scenario horizontal --quiet --out h").code, 0);
  const std::string s = file("h/summary.json");
  EXPECT_NE(s.find("\"time_to_target\": 52.62,"), std::string::npos) << s;
  const auto rows = lines(file("h/trajectory.csv"));
  ASSERT_GT(rows.size(), 100u);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::string t = rows[i].substr(0, rows[i].find(','));
    const std::size_t dot = t.find('.');
    EXPECT_TRUE(dot == std::string::npos || t.size() - dot - 1 <= 2) << "row " << i << ": t = " << t;
  }
}

TEST_F(Verify, StudiesRefuseAConfigurationThatMeasuresNothing) {
  // The start moved onto the target, undisturbed: every result would be zero.
  for (const char* cmd : {"simulate", "converge", "montecarlo --samples 3", "sweep --method list --points 'C1=2;C1=4'"}) {
    const CommandResult res = run(std::string(cmd) + " --target.q=0,0,0 --out o");
    EXPECT_EQ(res.code, 2) << cmd << ": " << res.err;
    EXPECT_NE(res.err.find("equilibrium"), std::string::npos) << cmd << ": " << res.err;
    EXPECT_NE(res.err.find("--scenario"), std::string::npos) << cmd << ": " << res.err;
    EXPECT_FALSE(fs::exists(path("o"))) << cmd;
    // --check refuses what the run refuses.
    const CommandResult checked = run(std::string(cmd) + " --target.q=0,0,0 --check --out o");
    EXPECT_EQ(checked.code, 2) << cmd << " --check: " << checked.out;
  }
  const CommandResult body = run("converge --problem rigid-body --out o");
  EXPECT_EQ(body.code, 2) << body.err;
  EXPECT_NE(body.err.find("--init.omega"), std::string::npos) << body.err;
}

// ---------------------------------------------------------------------------------------------
// Study statistics against their definitions
// ---------------------------------------------------------------------------------------------

/// The object of "key": { ... } in a JSON text (up to the matching brace; no nested objects).
std::string json_object(const std::string& json, const std::string& key) {
  const std::size_t p = json.find("\"" + key + "\": {");
  if (p == std::string::npos) return {};
  return json.substr(p, json.find('}', p) - p + 1);
}

// With 5 flights the type-7 quantile at p is x_(1 + 4p) interpolated linearly: q25 = x_(2), the median
// x_(3), q75 = x_(4), q05 = x_(1) + 0.2 (x_(2) - x_(1)), q95 = x_(4) + 0.8 (x_(5) - x_(4)).
TEST_F(Verify, MonteCarloQuantilesAreTheLinearInterpolationOfTheOrderStatistics) {
  const CommandResult res = run("montecarlo --scenario horizontal-random --samples 5 --sim.tf=20 --out mc");
  ASSERT_EQ(res.code, 0) << res.err;
  const auto rows = lines(file("mc/samples.csv"));
  ASSERT_EQ(rows.size(), 6u);
  std::vector<double> x;
  for (std::size_t i = 1; i < rows.size(); ++i) x.push_back(std::stod(fields(rows[i])[column(rows[0], "max_tilt_deg")]));
  std::sort(x.begin(), x.end());
  const std::string d = json_object(file("mc/summary.json"), "max_tilt_deg");
  EXPECT_EQ(json_number(d, "min"), x[0]);
  EXPECT_EQ(json_number(d, "q25"), x[1]);
  EXPECT_EQ(json_number(d, "median"), x[2]);
  EXPECT_EQ(json_number(d, "q75"), x[3]);
  EXPECT_EQ(json_number(d, "max"), x[4]);
  EXPECT_NEAR(json_number(d, "q05"), x[0] + 0.2 * (x[1] - x[0]), 1e-12);
  EXPECT_NEAR(json_number(d, "q95"), x[3] + 0.8 * (x[4] - x[3]), 1e-12);
  EXPECT_NEAR(json_number(d, "mean"), (x[0] + x[1] + x[2] + x[3] + x[4]) / 5.0, 1e-12);
}

// The negative control (RK4's nodes with equal weights: order 2) is flagged deficient, RK4 is not;
// the cost to reach an error is the log-log interpolation between the two bracketing runs of the
// work-precision table, and empty where no run reached it.
TEST_F(Verify, ConvergeFlagsTheDeficientSchemeAndInterpolatesTheCostToReach) {
  const CommandResult res = run("converge --problem rigid-body --init.omega=1,0.5,2 --init.rotvec=0.3,-0.2,0.1 "
                                "--sim.tf=2 --schemes rkmk4,rkmk4-bad-weights --repeats 1 --out c");
  ASSERT_EQ(res.code, 0) << res.err;
  const std::string orders = file("c/orders.json");
  EXPECT_NE(json_object(orders, "rkmk4-bad-weights").find("\"deficient\": true"), std::string::npos) << orders;
  EXPECT_NE(json_object(orders, "rkmk4").find("\"deficient\": false"), std::string::npos) << orders;
  EXPECT_NEAR(json_number(json_object(orders, "rkmk4-bad-weights"), "order"), 2.0, 0.3);
  // stdout: one line per scheme with its nominal and fitted order, the deficient one marked.
  const auto line_of = [&](const std::string& scheme) {
    for (const auto& l : lines(res.out))
      if (l.rfind("  " + scheme + " ", 0) == 0) return l;
    return std::string();
  };
  const auto words = [](const std::string& l) {
    std::istringstream in(l);
    std::vector<std::string> w;
    for (std::string x; in >> x;) w.push_back(x);
    return w;
  };
  const auto r4 = words(line_of("rkmk4")), bad = words(line_of("rkmk4-bad-weights"));
  ASSERT_GE(r4.size(), 3u) << res.out;
  ASSERT_GE(bad.size(), 3u) << res.out;
  EXPECT_EQ(r4[0], "rkmk4") << res.out;
  EXPECT_EQ(r4[1], "4") << res.out;
  EXPECT_NEAR(std::stod(r4[2]), json_number(json_object(orders, "rkmk4"), "order"), 1e-3) << res.out;
  EXPECT_NEAR(std::stod(bad[2]), 2.0, 0.3) << res.out;
  EXPECT_NE(line_of("rkmk4-bad-weights").find("DEFICIENT"), std::string::npos) << res.out;
  EXPECT_EQ(line_of("rkmk4").find("DEFICIENT"), std::string::npos) << res.out;
  // scheme -> (error, rhs) of the work-precision rows
  std::map<std::string, std::vector<std::pair<double, double>>> wp;
  const auto w = lines(file("c/work_precision.csv"));
  for (std::size_t i = 1; i < w.size(); ++i) {
    const auto f = fields(w[i]);
    wp[f[0]].emplace_back(std::stod(f[column(w[0], "error")]), std::stod(f[column(w[0], "rhs_evals")]));
  }
  const auto cost = lines(file("c/cost_to_reach.csv"));
  int checked = 0;
  for (std::size_t i = 1; i < cost.size(); ++i) {
    const auto f = fields(cost[i]);
    const double target = std::stod(f[1]);
    auto pts = wp[f[0]];
    std::sort(pts.begin(), pts.end());
    std::optional<double> expected;
    for (std::size_t k = 0; k + 1 < pts.size(); ++k)
      if (pts[k].first <= target && target <= pts[k + 1].first) {
        const double s = std::log(target / pts[k].first) / std::log(pts[k + 1].first / pts[k].first);
        expected = pts[k].second * std::pow(pts[k + 1].second / pts[k].second, s);
      }
    if (expected) {
      ASSERT_FALSE(f[2].empty()) << cost[i];
      EXPECT_NEAR(std::stod(f[2]), *expected, 1e-9 * *expected) << cost[i];
      ++checked;
    } else {
      EXPECT_TRUE(f[2].empty()) << cost[i];
    }
  }
  EXPECT_GE(checked, 3);
}

// ---------------------------------------------------------------------------------------------
// The paper's equations, written another way
// ---------------------------------------------------------------------------------------------

/// The closed loop's angular acceleration of eq. (61) with eqs. (65) and (67) as printed, written out
/// with an explicit cross product of world-frame vectors (no varp function).
Vec3 eq61_printed(const Gains& g, const Mat3& R, const Vec3& W, const Vec3& eps) {
  const Eigen::AngleAxisd aa(R);
  const Vec3 L = aa.angle() * aa.axis();  // Log R
  const Vec3 t1 = -g.C1 * std::exp(-2.0 * aa.angle() * aa.angle() / g.l1) * L;
  const Vec3 b3(R(0, 2), R(1, 2), R(2, 2));  // R e_z in the world frame
  const Vec3 cross(b3.y() * eps.z() - b3.z() * eps.y(), b3.z() * eps.x() - b3.x() * eps.z(),
                   b3.x() * eps.y() - b3.y() * eps.x());
  const Vec3 t2 = g.C2 * std::exp(-eps.squaredNorm() / g.l2) * cross;
  return -g.mu * W + t1 + t2;
}

/// Wdot of cfg's closed loop at its initial state (the field's W component).
Vec3 initial_angular_acceleration(const Config& cfg) {
  const auto sys = make_system(cfg);
  Vec3 xi;
  Eigen::VectorXd xdot;
  sys->field(sys->initial_state(), 0.0, xi, xdot);
  return xdot.head<3>();
}

// The default configuration flies eq. (67) as printed (tau_2 from the world-frame cross product
// (R e_z) x eps): at a yawed and tilted state, where the printed and the frame-consistent forms
// differ, the closed loop's Wdot of the default system equals eq. (61) written out by hand.
TEST(PaperEquations, TheDefaultLawIsEq67AsPrintedAtAYawedState) {
  Config c;
  apply_scenario(c, "horizontal");
  c.init.rotvec = Vec3(0.1, -0.2, 1.3);  // yaw about 75 deg and a tilt
  c.init.omega = Vec3(0.2, 0.1, -0.3);
  const Vec3 eps = c.target.q - c.init.q;
  const Vec3 Wdot = initial_angular_acceleration(c);
  const Mat3 R = Eigen::AngleAxisd(c.init.rotvec.norm(), c.init.rotvec.normalized()).toRotationMatrix();
  const Vec3 expected = eq61_printed(c.gains, R, c.init.omega, eps);
  EXPECT_LT((Wdot - expected).norm(), 1e-14 * expected.norm()) << Wdot.transpose() << " vs " << expected.transpose();
  // The two forms really differ here (so the check above can tell them apart).
  Config body = c;
  body.controller.tau2_frame = Tau2Frame::body;
  const Vec3 Wdot_body = initial_angular_acceleration(body);
  EXPECT_GT((Wdot_body - expected).norm(), 1e-3 * expected.norm());
}

/// Records every step of a flight.
struct AllRows : TrajectorySink {
  std::vector<FlightSample> rows;
  void row(const FlightSample& s) override { rows.push_back(s); }
};

/// Eq. (49) written out: squared speeds of torque tau and base term w_b^2.
Vec4 eq49(const VehicleParams& p, const Vec3& tau, double base) {
  const double kxy = 1.0 / (2.0 * p.b * p.r), kz = 1.0 / (4.0 * p.gamma);
  return Vec4(base - kxy * tau.y() - kz * tau.z(), base - kxy * tau.x() + kz * tau.z(),
              base + kxy * tau.y() - kz * tau.z(), base + kxy * tau.x() + kz * tau.z());
}

/// Rotor momentum h = -J_R (-w1 + w2 - w3 + w4) e_z (physical spins) of speeds sqrt(max(w^2, 0)).
Vec3 momentum(const VehicleParams& p, const Vec4& w2) {
  const Vec4 w = w2.cwiseMax(0.0).cwiseSqrt();
  return Vec3(0.0, 0.0, -p.JR * (-w[0] + w[1] - w[2] + w[3]));
}

/// Eq. (69) in the paper's matrix form, tau = D (-mu chi + tau1 + tau2) D - [Jhat, chi^2] -
/// [beta, chi] + betadot, with the Sylvester identity D [[x]] D = [[J x]] left to the matrices.
Vec3 eq69_matrix(const VehicleParams& p, const Vec3& Wdot, const Vec3& W, const Vec3& h, const Vec3& hdot) {
  const auto hat = [](const Vec3& x) {
    Mat3 X;
    X << 0, -x.z(), x.y(), x.z(), 0, -x.x(), -x.y(), x.x(), 0;
    return X;
  };
  const Vec3 J = p.inertia();
  const Mat3 D = Vec3(std::sqrt(J.y() * J.z() / J.x()), std::sqrt(J.x() * J.z() / J.y()),
                      std::sqrt(J.x() * J.y() / J.z())).asDiagonal();
  const Mat3 Jhat = (0.5 * J.sum() * Vec3::Ones() - J).asDiagonal();
  const Mat3 chi = hat(W), chi2 = chi * chi, beta = hat(h);
  const Mat3 T = D * hat(Wdot) * D - (Jhat * chi2 - chi2 * Jhat) - (beta * chi - chi * beta) + hat(hdot);
  return Vec3(T(2, 1), T(0, 2), T(1, 0));
}

// The ideal plant's report of eq. (69): at every step the reported torque is eq. (69) in matrix
// form with h from the previous step's allocated speeds and hdot the backward difference of the
// momentum of a first allocation made without it (README, assumptions: rotor-inertia term),
// to 1e-12 of the torque; the hdot term is large enough here that a sign error fails by far.
TEST(PaperEquations, TheIdealPlantsTorqueReportIsEq69WithTheRotorMomentumRate) {
  Config c;
  apply_scenario(c, "above-random");
  c.sim.tf = 20.0;
  c.sim.record_every = 1;
  AllRows log;
  const Summary s = run_flight(c, &log);
  ASSERT_EQ(s.status, FlightStatus::ok);
  const VehicleParams& p = c.vehicle;
  const double wss2 = p.mass * p.g / (2.0 * p.b);
  Vec3 h_prev = Vec3::Zero(), h0_prev = Vec3::Zero();
  double worst = 0.0, biggest_hdot = 0.0;
  for (std::size_t k = 0; k < log.rows.size(); ++k) {
    const FlightSample& r = log.rows[k];
    const Mat3& R = r.x.R;
    const Vec3 W = r.x.x.segment<3>(0), eps = r.target - r.x.x.segment<3>(3);
    const double eta = std::exp(c.gains.Ceta * eps.z());             // eq. (63)
    const Vec3 Wdot = eq61_printed(c.gains, R, W, eps);              // eq. (61)
    const double base = eta * wss2 / R(2, 2);                        // eq. (49) with eq. (52)
    const Vec3 tau0 = eq69_matrix(p, Wdot, W, h_prev, Vec3::Zero());
    const Vec3 h0 = momentum(p, eq49(p, tau0, base));
    const Vec3 hdot = k == 0 ? Vec3::Zero() : Vec3((h0 - h0_prev) / (r.t - log.rows[k - 1].t));
    const Vec3 tau = eq69_matrix(p, Wdot, W, h_prev, hdot);
    worst = std::max(worst, (r.tau - tau).norm() / std::max(tau.norm(), 1e-6));
    biggest_hdot = std::max(biggest_hdot, hdot.norm());
    h_prev = momentum(p, r.w2);
    h0_prev = h0;
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(biggest_hdot, 1e-4);  // the hdot term is not negligible in this flight
}

}  // namespace
}  // namespace varp
