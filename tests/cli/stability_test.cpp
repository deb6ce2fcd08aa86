// `varp stability` and the hover linearisation (studies/linearize.hpp): the finite-difference
// Jacobian against closed forms, the hover data points of docs/studies/stability.md and the drag crossing against the
// Routh-Hurwitz boundary, every law and plant at hover (equilibrium, dimension, rotors = ideal
// without motor lag, the yaw instability of eq. (26)'s spin signs with motor lag), the damped
// law's drag sweep against its characteristic polynomials, the grids (jobs-independent, rows equal
// to direct flights), the step brackets (rerun directly) and the rejection of bad options.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/config.hpp"
#include "varp/sim/flight.hpp"
#include "varp/loops/double_varp_loop.hpp"
#include "varp/sim/lie_jacobian.hpp"
#include "varp/sim/linearize.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/stability/stability.hpp"
#include "csv.hpp"
#include "run_varp.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

using testing_support::Csv;
using testing_support::read_csv;
using testing_support::read_file;

/// Every number following `"key": ` in a JSON text, in order.
std::vector<double> json_numbers(const std::string& text, const std::string& key) {
  std::vector<double> v;
  const std::regex re("\"" + key + "\": (-?[0-9.eE+-]+)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    v.push_back(std::stod((*it)[1].str()));
  return v;
}

/// The softer gain set of docs/studies/stability.md (C1 = 2, C2 = 0.005).
Gains notes_gains() {
  Gains g;
  g.C1 = 2.0;
  g.l1 = 1.0;
  g.C2 = 0.005;
  g.l2 = 50.0;
  g.Ceta = 0.1;
  g.mu = 0.5;
  return g;
}
const char* kNotesGainFlags =
    "--gains.C1=2 --gains.l1=1 --gains.C2=0.005 --gains.l2=50 --gains.Ceta=0.1 --gains.mu=0.5";

/// A fresh working directory per test; `run` executes VARP_EXE there.
class stability_command : public testing_support::VarpCommandTest {
 protected:
  using Result = testing_support::CommandResult;
  /// Run `varp stability ARGS` in the working directory.
  Result run(const std::string& args) const { return VarpCommandTest::run("stability " + args); }
};

// ---------------------------------------------------------------------------------------------
// The Jacobian against closed forms
// ---------------------------------------------------------------------------------------------

/// A pure SO(3) attraction to Rt with friction: xi = -a Log(Rt^T R) + W, Wdot = -k Log(Rt^T R) - c W.
/// In the local coordinates R = Rt Exp(dtheta) the field is exactly linear along each coordinate
/// axis (Log(Exp(dtheta)) = dtheta, dexp^-1(dtheta) dtheta = dtheta), with Jacobian
/// [[-a I, I], [-k I, -c I]].
struct Attraction {
  using state_type = LieState<3>;
  using deriv_type = LieTangent<3>;
  Mat3 Rt;
  double a, k, c;
  void operator()(const state_type& s, double, deriv_type& d) const {
    const Vec3 L = so3::Log(Rt.transpose() * s.R);
    d.xi = -a * L + s.x;
    d.x = -k * L - c * s.x;
  }
};

TEST(lie_jacobian, PureSo3AttractionAtARotatedEquilibriumMatchesItsClosedForm) {
  Attraction sys{so3::Exp(Vec3(0.3, -1.1, 0.7)), 0.4, 2.5, 0.6};
  LieState<3> eq;
  eq.R = sys.Rt;
  const Eigen::MatrixXd A = lie_jacobian(sys, eq);
  Eigen::MatrixXd exact = Eigen::MatrixXd::Zero(6, 6);
  exact.block<3, 3>(0, 0) = -sys.a * Mat3::Identity();
  exact.block<3, 3>(0, 3) = Mat3::Identity();
  exact.block<3, 3>(3, 0) = -sys.k * Mat3::Identity();
  exact.block<3, 3>(3, 3) = -sys.c * Mat3::Identity();
  EXPECT_LT((A - exact).cwiseAbs().maxCoeff(), 1e-7) << A;
  // Its spectrum: s^2 + (a + c) s + (a c + k) = 0, a complex pair of real part -(a + c)/2.
  const Spectrum sp = spectrum(A);
  ASSERT_EQ(sp.eigenvalues.size(), 6u);
  EXPECT_NEAR(sp.abscissa, -(sys.a + sys.c) / 2.0, 1e-7);
  const double im = std::sqrt(sys.a * sys.c + sys.k - 0.25 * (sys.a + sys.c) * (sys.a + sys.c));
  EXPECT_NEAR(sp.eigenvalues.front().imag(), im, 1e-7);  // sorted: +im first
  for (std::size_t i = 1; i < sp.eigenvalues.size(); ++i)
    EXPECT_LE(sp.eigenvalues[i].real(), sp.eigenvalues[i - 1].real());
}

/// eq. (68) linearised by hand at hover (R = I, W = 0, q = q_t, v = 0), delta = (dtheta, dW, dq, dv):
///   dtheta' = dW;  dW' = -C1 dtheta - mu dW + C2 (dq_y, -dq_x, 0)  (tau2 = C2 e_z x (q_t - q));
///   dq' = dv;      dv' = g (dtheta_y, -dtheta_x, -C_eta dq_z) - Gamma dv / M.
/// Both tau2 frames agree at R = I (the two forms differ by R only, and eps = 0 there).
Eigen::MatrixXd hover_jacobian_by_hand(const Config& c) {
  const Gains& k = c.gains;
  const VehicleParams& p = c.vehicle;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(12, 12);
  A.block<3, 3>(0, 3) = Mat3::Identity();
  A.block<3, 3>(3, 0) = -k.C1 * Mat3::Identity();
  A.block<3, 3>(3, 3) = -k.mu * Mat3::Identity();
  A(3, 7) = k.C2;
  A(4, 6) = -k.C2;
  A.block<3, 3>(6, 9) = Mat3::Identity();
  A(9, 1) = p.g;
  A(10, 0) = -p.g;
  A(11, 8) = -p.g * k.Ceta;  // dvdot_z / dq_z = -g C_eta
  for (int i = 0; i < 3; ++i) A(9 + i, 9 + i) = -p.drag[i] / p.mass;
  return A;
}

TEST(hover_jacobian, ClosedLoopMatchesTheHandDerivedLinearisationInBothFrames) {
  for (const Tau2Frame frame : {Tau2Frame::world, Tau2Frame::body}) {
    Config c;
    c.gains = notes_gains();
    c.target.q = Vec3(4.0, -1.0, 2.0);
    c.controller.tau2_frame = frame;
    EXPECT_LT(hover_residual(c), 1e-12);
    const Eigen::MatrixXd A = hover_jacobian(c);
    EXPECT_LT((A - hover_jacobian_by_hand(c)).cwiseAbs().maxCoeff(), 1e-7)
        << tau2_frame_text(frame) << "\n"
        << A;
  }
}

TEST(hover_jacobian, SpectralAbscissaAtZeroDragIsTheHorizontalQuarticsRoot) {
  // Horizontal channel at Gamma = 0: s^4 + mu s^3 + C1 s^2 + g C2 = 0 has no s term, so by
  // Routh-Hurwitz it has a root with positive real part; the vertical pair is +-i sqrt(g C_eta).
  Config c;
  c.gains = notes_gains();
  c.vehicle.drag = Vec3::Zero();
  const Spectrum sp = spectrum(hover_jacobian(c));
  EXPECT_GT(sp.abscissa, 0.0);
  const std::complex<double> s = sp.eigenvalues.front();
  const Gains& k = c.gains;
  const std::complex<double> quartic = s * s * s * s + k.mu * s * s * s + k.C1 * s * s + c.vehicle.g * k.C2;
  EXPECT_LT(std::abs(quartic), 1e-8);
}

// ---------------------------------------------------------------------------------------------
// Every law and plant at hover
// ---------------------------------------------------------------------------------------------

// hover_jacobian goes through the law registry for every law; for the paper's law on the ideal plant
// that system is eq. (68) as DoubleVarpLoop evaluates it, so the matrix must be the one the
// stability study computed from the eq. (68) loop before the generalisation, bit for bit (the committed
// results and the numbers of docs/studies/stability.md rest on it).
TEST(hover_jacobian, ThePapersLawOnTheIdealPlantIsTheDoubleVarpLoopJacobianBitForBit) {
  for (const Tau2Frame frame : {Tau2Frame::world, Tau2Frame::body})
    for (const Vec3& drag : {Vec3(0.1, 0.1, 0.15), Vec3(Vec3::Zero())}) {
      Config c;
      c.target.q = Vec3(4.0, -1.0, 2.0);
      c.controller.tau2_frame = frame;
      c.vehicle.drag = drag;
      const Config h = hover_config(c);
      const Eigen::MatrixXd ref = lie_jacobian(make_double_varp_loop(h), hover_equilibrium(c));
      const Eigen::MatrixXd A = hover_jacobian(c);
      ASSERT_EQ(A.rows(), 12);
      EXPECT_TRUE((A.array() == ref.array()).all()) << tau2_frame_text(frame) << "\n" << A - ref;
      EXPECT_EQ(hover_residual(c), 0.0);
    }
}

const char* const kLaws[] = {"double-varp", "double-varp-damped", "so3-varp-full", "geometric-se3"};

/// cfg with `law` on `plant` (motor_tau only matters on the rotors plant) at a target off the origin.
Config law_config(const std::string& law, const std::string& plant, double motor_tau,
                  RotorSpin spin = RotorSpin::physical) {
  Config c;
  c.controller.law = law;
  c.controller.plant = plant;
  c.vehicle.motor_tau = motor_tau;
  c.vehicle.rotor_spin = spin;
  c.target.q = Vec3(4.0, -1.0, 2.0);
  return c;
}

// The hover point R = I, W = 0, q = q_t, v = 0 (reference system at rest, motors at the hover
// speed) is an equilibrium of every law on both plants, and the linearisation has the state of
// its system: delta = (dtheta, dW, dq, dv) (12), so3-varp-full's reference system (e, W_m) of
// eq. (36) (+6), the motors of the rotors plant with motor_tau > 0 (+4).
TEST(hover_jacobian, EveryLawOnEveryPlantIsAtEquilibriumWithItsSystemsDimension) {
  for (const std::string law : kLaws)
    for (const double motor_tau : {-1.0, 0.0, 0.02}) {  // -1: ideal plant
      for (const RotorSpin spin : {RotorSpin::paper, RotorSpin::physical}) {
        const bool ideal = motor_tau < 0.0;
        const Config c = law_config(law, ideal ? "ideal" : "rotors", ideal ? 0.05 : motor_tau, spin);
        const int dim = 12 + (law == "so3-varp-full" ? 6 : 0) + (motor_tau > 0.0 ? 4 : 0);
        const std::string what = law + (ideal ? " ideal" : " rotors, motor_tau " + std::to_string(motor_tau)) +
                                 (spin == RotorSpin::paper ? ", paper spins" : ", physical spins");
        EXPECT_LT(hover_residual(c), 1e-9) << what;
        const HoverLayout l = hover_layout(c);
        EXPECT_EQ(l.dim(), dim) << what;
        EXPECT_EQ(l.motors, motor_tau > 0.0 ? 4 : 0) << what;
        const Eigen::MatrixXd A = hover_jacobian(c);
        EXPECT_EQ(A.rows(), dim) << what;
        EXPECT_EQ(A.cols(), dim) << what;
        EXPECT_TRUE(A.allFinite()) << what;
      }
    }
}

// The dynamics-replacement claim at linear order: at hover no rotor clips, the allocation (eq. 49)
// inverts eq. (26)'s torque and thrust exactly and h = 0 (equal speeds), so with instantaneous
// motors the rotors plant has the ideal plant's Jacobian for every law (to finite-difference
// accuracy), whichever spin signs.
TEST(hover_jacobian, WithoutMotorLagTheRotorsPlantHasTheIdealPlantsJacobian) {
  for (const std::string law : kLaws)
    for (const RotorSpin spin : {RotorSpin::paper, RotorSpin::physical}) {
      const Eigen::MatrixXd Ai = hover_jacobian(law_config(law, "ideal", 0.0, spin));
      const Eigen::MatrixXd Ar = hover_jacobian(law_config(law, "rotors", 0.0, spin));
      ASSERT_EQ(Ai.rows(), Ar.rows()) << law;
      EXPECT_LT((Ai - Ar).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + Ai.cwiseAbs().maxCoeff())) << law;
    }
}

/// The fraction of an eigenvector's weight in the yaw channel's physical states (dtheta_z, dW_z)
/// among the 12 of the quadcopter.
double yaw_share(const Eigen::VectorXcd& v) {
  double all = 0.0;
  for (int i = 0; i < 12; ++i) all += std::norm(v[i]);
  return (std::norm(v[2]) + std::norm(v[5])) / all;
}

// Motor lag on the rotors plant (README "Plants and control laws"): with eq. (26)'s pairing of h
// and the yaw drag torque, the reaction of the rotors' spin-up puts a right-half-plane zero at
// 1 / (J_R sum_i 1/(8 gamma w_i)) = 8 rad/s into the yaw channel, which the controller cannot
// cancel (hdot_c = 0): any lag makes the hover unstable in yaw, for every law. With the physical
// pairing the reaction torque is cancelled exactly (consistent_hdot), and the laws whose ideal
// hover is stable stay stable in this lag range.
TEST(hover_jacobian, MotorLagMakesYawUnstableWithEq26SpinsAndNotWithPhysicalSpins) {
  for (const std::string law : {"double-varp", "double-varp-damped", "geometric-se3"})
    for (const double motor_tau : {0.005, 0.02, 0.05}) {
      const Spectrum paper = spectrum(hover_jacobian(law_config(law, "rotors", motor_tau, RotorSpin::paper)), true);
      EXPECT_GT(paper.abscissa, 1e-3) << law << " " << motor_tau;
      EXPECT_GT(yaw_share(paper.eigenvectors.front()), 0.5) << law << " " << motor_tau;
      const Spectrum phys = spectrum(hover_jacobian(law_config(law, "rotors", motor_tau, RotorSpin::physical)));
      EXPECT_LT(phys.abscissa, -1e-2) << law << " " << motor_tau;
    }
}

// ---------------------------------------------------------------------------------------------
// The hover data points and the drag crossing, through the command
// ---------------------------------------------------------------------------------------------

/// The Routh-Hurwitz boundary of the horizontal channel with isotropic drag gamma (kg/s):
/// p(s) = (s^2 + mu s + C1)(s^2 + b s) + g C2, b = gamma / M, has a pair on the imaginary axis
/// where a3 a2 a1 = a1^2 + a3^2 a0 (a3 = mu + b, a2 = C1 + mu b, a1 = C1 b, a0 = g C2).
double hurwitz_crossing(const Gains& k, const VehicleParams& p) {
  const auto h = [&](double gamma) {
    const double b = gamma / p.mass, a3 = k.mu + b, a2 = k.C1 + k.mu * b, a1 = k.C1 * b, a0 = p.g * k.C2;
    return a3 * a2 * a1 - a1 * a1 - a3 * a3 * a0;
  };
  double lo = 0.0, hi = 0.01;  // h(0) < 0 (unstable), h(0.01) > 0
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (h(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST_F(stability_command, ReproducesTheNotesHoverAbscissaeAndTheDragCrossing) {
  const Result r = run(std::string("--out run --analyses hover,drag --drag-sweep 0:0.1:11 ") + kNotesGainFlags);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"hover.json", "drag_sweep.csv", "drag_crossing.json", "config.ini", "manifest.json"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "run" / f)) << f;

  // Hover data points: +0.0032 at Gamma = 0, -0.0046 at 0.01 I, -0.075 at diag(0.1, 0.1, 0.1); tolerance:
  // half a unit of the last digit given.
  const Csv d = read_csv(dir_ / "run/drag_sweep.csv");
  std::map<std::string, std::map<std::string, double>> a;  // variant -> gamma -> abscissa
  for (const auto& row : d.rows)
    if (row[d.col("kind")] == "isotropic")
      a[row[d.col("variant")]][row[d.col("gamma")]] = std::stod(row[d.col("spectral_abscissa")]);
  ASSERT_EQ(a.size(), 2u);
  for (const auto& [variant, by_gamma] : a) {
    ASSERT_TRUE(by_gamma.count("0") && by_gamma.count("0.01") && by_gamma.count("0.1")) << variant;
    EXPECT_GT(by_gamma.at("0"), 0.0) << variant;
    EXPECT_LT(by_gamma.at("0.01"), 0.0) << variant;
    EXPECT_NEAR(by_gamma.at("0"), 0.0032, 5e-5) << variant;
    EXPECT_NEAR(by_gamma.at("0.01"), -0.0046, 5e-5) << variant;
    EXPECT_NEAR(by_gamma.at("0.1"), -0.075, 5e-4) << variant;
  }

  // The crossing: inside (0, 0.01), bisected to 1e-6, on the Routh-Hurwitz boundary.
  const std::string cj = read_file(dir_ / "run/drag_crossing.json");
  const std::vector<double> crossings = json_numbers(cj, "crossing");
  ASSERT_EQ(crossings.size(), 2u) << cj;
  Config c;
  c.gains = notes_gains();
  const double exact = hurwitz_crossing(c.gains, c.vehicle);
  for (const double x : crossings) {
    EXPECT_GT(x, 0.0);
    EXPECT_LT(x, 0.01);
    EXPECT_NEAR(x, exact, 1e-6);
  }

  // hover.json at the configured drag diag(0.1, 0.1, 0.15): the horizontal pair -0.0747 leads
  // (the vertical pair is at -0.15 / (2 M) = -0.115).
  const std::string hj = read_file(dir_ / "run/hover.json");
  const std::vector<double> ab = json_numbers(hj, "spectral_abscissa");
  ASSERT_EQ(ab.size(), 2u) << hj;
  for (const double x : ab) EXPECT_NEAR(x, -0.075, 5e-4);
}

/// Roots of the monic polynomial s^n + c[0] s^(n-1) + ... + c[n-1] (companion matrix).
std::vector<std::complex<double>> roots(const std::vector<double>& c) {
  const int n = static_cast<int>(c.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) M(0, j) = -c[static_cast<std::size_t>(j)];
  for (int i = 1; i < n; ++i) M(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  std::vector<std::complex<double>> r;
  for (int i = 0; i < n; ++i) r.push_back(es.eigenvalues()[i]);
  return r;
}

/// Spectral abscissa of the VARP laws (velocity gain kv; 0 = the paper's law) at hover on the ideal
/// plant with isotropic drag gamma, from the decoupled channels of eq. (68) with laws.hpp's steer
/// eps - kv v (b = gamma / M):
///   horizontal (twice): (s^2 + mu s + C1)(s^2 + b s) + g C2 (kv s + 1),
///   yaw:                s^2 + mu s + C1,
///   vertical:           s^2 + (g C_eta kv + b) s + g C_eta.
double varp_channel_abscissa(const Gains& k, const VehicleParams& p, double kv, double gamma) {
  const double b = gamma / p.mass, g = p.g;
  double a = -1e300;
  for (const auto& poly : {std::vector<double>{b + k.mu, k.C1 + k.mu * b, k.C1 * b + g * k.C2 * kv, g * k.C2},
                           std::vector<double>{k.mu, k.C1}, std::vector<double>{g * k.Ceta * kv + b, g * k.Ceta}})
    for (const auto& r : roots(poly)) a = std::max(a, r.real());
  return a;
}

/// The raw value after `"key": ` for every occurrence of key in a JSON text (numbers, true, false,
/// null), in order.
std::vector<std::string> json_tokens(const std::string& text, const std::string& key) {
  std::vector<std::string> v;
  const std::regex re("\"" + key + "\": (-?[0-9.eE+-]+|true|false|null)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
    v.push_back((*it)[1].str());
  return v;
}

// The question whether hover stability of the paper's law depends on the drag: does
// the damped law remove that dependence? At Gamma = 0 the paper's law is unstable (its horizontal
// quartic has no s term: Routh-Hurwitz) and the damped law is stable; over the whole drag sweep
// the damped law stays stable (no crossing) while the paper's law crosses at the Routh-Hurwitz
// boundary. Every isotropic sweep row of both laws is the rightmost root of their characteristic
// polynomials (varp_channel_abscissa). so3-varp-full: its reference error e is autonomous and
// undamped (e'' = -kappa e: eq. 36 feeds back the attitude error only) and drives the rest, which
// is the paper's loop in R_m, so its spectrum is the paper's plus +-i sqrt(kappa): the paper's
// abscissa where that is positive, marginal (neither stable nor a crossing) where the drag has
// made it negative. geometric-se3 (positive gains: Lee et al.'s exponentially stable hover) is
// stable throughout.
TEST_F(stability_command, TheDampedLawIsStableWithoutDragAndOverTheWholeDragSweep) {
  const Result r = run("--out run --analyses hover,drag --variants all --vehicle.drag=0,0,0 --drag-sweep 0:0.2:41");
  ASSERT_EQ(r.code, 0) << r.err;
  const Config defaults;

  // hover.json at Gamma = 0: the five variants in controller_variants() order.
  const std::string hj = read_file(dir_ / "run/hover.json");
  const std::vector<double> ab = json_numbers(hj, "spectral_abscissa");
  const std::vector<std::string> stable = json_tokens(hj, "stable");
  ASSERT_EQ(ab.size(), 5u) << hj;
  ASSERT_EQ(stable.size(), 5u) << hj;
  EXPECT_GT(ab[0], 1e-3);  // double-varp/world
  EXPECT_GT(ab[1], 1e-3);  // double-varp/body
  EXPECT_EQ(stable[0], "false");
  EXPECT_LT(ab[2], -1e-2);  // double-varp-damped
  EXPECT_EQ(stable[2], "true");
  EXPECT_NEAR(ab[2], varp_channel_abscissa(defaults.gains, defaults.vehicle, defaults.gains.kv, 0.0), 1e-6);
  EXPECT_NEAR(ab[3], ab[0], 1e-8);  // so3-varp-full: the paper's positive abscissa
  EXPECT_EQ(stable[3], "false");
  EXPECT_LT(ab[4], -1e-2);  // geometric-se3
  EXPECT_EQ(stable[4], "true");
  const std::vector<double> residuals = json_numbers(hj, "residual");
  ASSERT_EQ(residuals.size(), 5u);
  for (const double x : residuals) EXPECT_LT(std::fabs(x), 1e-9);
  // so3-varp-full's Jacobian is 18 x 18 (the reference system e, W_m): its coordinates are named.
  EXPECT_NE(hj.find("\"coordinates\": \"delta = (dtheta, dW, dq, dv, de, dW_m) in R^18\""), std::string::npos);

  // drag_sweep.csv: the VARP laws' rows are their channel polynomials' rightmost roots; the damped
  // law is stable at every point.
  const Csv d = read_csv(dir_ / "run/drag_sweep.csv");
  int damped_rows = 0, paper_rows = 0;
  for (const auto& row : d.rows) {
    if (row[d.col("kind")] != "isotropic") continue;
    const std::string& var = row[d.col("variant")];
    const double gamma = std::stod(row[d.col("gamma")]), a = std::stod(row[d.col("spectral_abscissa")]);
    if (var == "double-varp-damped") {
      ++damped_rows;
      EXPECT_LT(a, -0.05) << "gamma " << gamma;
      EXPECT_NEAR(a, varp_channel_abscissa(defaults.gains, defaults.vehicle, defaults.gains.kv, gamma), 1e-6) << gamma;
    } else if (var == "double-varp/world") {
      ++paper_rows;
      EXPECT_NEAR(a, varp_channel_abscissa(defaults.gains, defaults.vehicle, 0.0, gamma), 1e-6) << gamma;
    }
  }
  EXPECT_EQ(damped_rows, 41);
  EXPECT_EQ(paper_rows, 41);

  // drag_crossing.json: the paper's law crosses on the Routh-Hurwitz boundary, the damped law and
  // geometric-se3 are stable throughout, so3-varp-full is marginal: no crossing claimed.
  const std::string cj = read_file(dir_ / "run/drag_crossing.json");
  EXPECT_EQ(json_tokens(cj, "found"), (std::vector<std::string>{"true", "true", "false", "false", "false"})) << cj;
  const std::vector<double> crossings = json_numbers(cj, "crossing");
  ASSERT_EQ(crossings.size(), 2u) << cj;
  for (const double x : crossings) EXPECT_NEAR(x, hurwitz_crossing(defaults.gains, defaults.vehicle), 1e-6);
  const std::vector<std::string> ct = json_tokens(cj, "crossing");
  ASSERT_EQ(ct.size(), 5u);
  for (std::size_t i = 2; i < 5; ++i) EXPECT_EQ(ct[i], "null") << i;
  EXPECT_EQ(json_tokens(cj, "stable_throughout"), (std::vector<std::string>{"true", "false", "true"})) << cj;
  const std::vector<double> marginal = json_numbers(cj, "marginal_points");
  ASSERT_EQ(marginal.size(), 3u);
  EXPECT_EQ(marginal[0], 0.0);
  EXPECT_GT(marginal[1], 0.0);  // so3-varp-full, once the drag has damped its drone part
  EXPECT_EQ(marginal[2], 0.0);
  EXPECT_NE(cj.find("\"note\": \"no crossing in the sweep: stable over the whole sweep\""), std::string::npos) << cj;
  EXPECT_NE(r.out.find("drag crossing double-varp-damped: none in the sweep 0:0.2:41 (stable over the whole sweep"),
            std::string::npos)
      << r.out;
}

// Without --variants the study keeps its two variants (the committed results' hover.json and
// drag files), and a variant may be named more than once (and through `all`) without repeating.
TEST_F(stability_command, VariantsDefaultToThePapersLawInBothFramesAndAllListsEachOnce) {
  const Result r1 = run("--out def --analyses hover");
  ASSERT_EQ(r1.code, 0) << r1.err;
  const std::string def = read_file(dir_ / "def/hover.json");
  EXPECT_EQ(json_numbers(def, "spectral_abscissa").size(), 2u);
  EXPECT_EQ(def.find("\"coordinates\": \"delta = (dtheta, dW, dq, dv, "), std::string::npos);  // no per-variant key
  const Result r2 = run("--out all --analyses hover --variants geometric-se3,all");
  ASSERT_EQ(r2.code, 0) << r2.err;
  const std::string all = read_file(dir_ / "all/hover.json");
  const std::regex name_re("\"name\": \"([^\"]+)\"");
  std::vector<std::string> names;
  for (auto it = std::sregex_iterator(all.begin(), all.end(), name_re); it != std::sregex_iterator(); ++it)
    names.push_back((*it)[1].str());
  EXPECT_EQ(names, (std::vector<std::string>{"geometric-se3", "double-varp/world", "double-varp/body",
                                             "double-varp-damped", "so3-varp-full"}));
}

// ---------------------------------------------------------------------------------------------
// Grids
// ---------------------------------------------------------------------------------------------

const char* kGridArgs =
    "--analyses gains,basin --x gains.C1=2:6:3 --y gains.C2=log:0.01:0.04:3 "
    "--tilt 0:40:3 --omega 0:1:3 --yaw 0,90";

TEST_F(stability_command, GridsAreByteIdenticalForOneAndTwoJobsAndRowsEqualDirectFlights) {
  const Result r1 = run(std::string("--out j1 --jobs 1 ") + kGridArgs);
  ASSERT_EQ(r1.code, 0) << r1.err;
  const Result r2 = run(std::string("--out j2 --jobs 2 ") + kGridArgs);
  ASSERT_EQ(r2.code, 0) << r2.err;
  for (const char* f : {"gain_map.csv", "basin.csv", "config.ini"})
    EXPECT_EQ(read_file(dir_ / "j1" / f), read_file(dir_ / "j2" / f)) << f;
  EXPECT_TRUE(entries_starting_with("j1.partial").empty());  // resume logs removed

  // gain_map.csv: 2 variants x 3 x 3, the header names the parameters; a row equals a direct flight.
  const Csv g = read_csv(dir_ / "j1/gain_map.csv");
  ASSERT_EQ(g.rows.size(), 18u);
  EXPECT_EQ(g.header[2], "gains.C1");
  EXPECT_EQ(g.header[3], "gains.C2");
  EXPECT_EQ(g.rows[0][3], "0.01");
  EXPECT_EQ(g.rows[1][3], "0.02");  // geometric: sqrt(0.01 * 0.04)
  const auto flight_cells = [](const Summary& s) {
    return std::string(to_string(s.status)) + "," + (s.time_to_target ? csv_number(*s.time_to_target) : "") + "," +
           csv_number(s.final_distance) + "," + csv_number(s.peak_effort) + "," + (s.realizable ? "1" : "0") + "," +
           csv_number(s.max_tilt_deg) + "," + csv_number(s.t_end);
  };
  {
    const std::size_t k = 13;  // body frame, C1 = 4, C2 = 0.02
    const auto& row = g.rows[k];
    Config c;
    apply_scenario(c, "horizontal");
    c.controller.tau2_frame = row[1] == "body" ? Tau2Frame::body : Tau2Frame::world;
    set_param(c, "gains.C1", row[2]);
    set_param(c, "gains.C2", row[3]);
    const std::string expected = row[0] + "," + row[1] + "," + row[2] + "," + row[3] + "," + flight_cells(run_flight(c));
    EXPECT_EQ(g.lines[k], expected);
  }

  // basin.csv: the origin succeeds for every variant and yaw 0; a row equals a direct flight.
  const Csv b = read_csv(dir_ / "j1/basin.csv");
  ASSERT_EQ(b.rows.size(), 2u * 2u * 3u * 3u);
  int origins = 0;
  for (const auto& row : b.rows)
    if (row[b.col("yaw_deg")] == "0" && row[b.col("tilt_deg")] == "0" && row[b.col("omega")] == "0") {
      ++origins;
      EXPECT_EQ(row[b.col("success")], "1") << row[1];
      EXPECT_EQ(row[b.col("status")], "ok");
    }
  EXPECT_EQ(origins, 2);
  {
    const std::size_t k = 9 + 5;  // world frame, yaw 90, tilt 20, omega 1
    const auto& row = b.rows[k];
    ASSERT_EQ(row[2], "90");
    Config c;
    apply_scenario(c, "horizontal");
    c.controller.tau2_frame = row[1] == "body" ? Tau2Frame::body : Tau2Frame::world;
    const double deg = so3::kPi / 180.0;
    const double yaw = std::stod(row[2]) * deg, tilt = std::stod(row[3]) * deg, omega = std::stod(row[4]);
    c.init.rotvec = so3::Log(so3::Exp(yaw * Vec3::UnitZ()) * so3::Exp(tilt * Vec3::UnitX()));
    c.init.omega = omega * Vec3::UnitX();
    const Summary s = run_flight(c);
    const bool success = s.status == FlightStatus::ok && s.time_to_target && s.realizable;
    const std::string expected =
        row[0] + "," + row[1] + "," + row[2] + "," + row[3] + "," + row[4] + "," + (success ? "1" : "0") + "," + flight_cells(s);
    EXPECT_EQ(b.lines[k], expected);
  }
}

// ---------------------------------------------------------------------------------------------
// The settling floor
// ---------------------------------------------------------------------------------------------

TEST_F(stability_command, FloorReachesTheDragFloorOverTheBoxAndItsGridRowsAreDirectFlights) {
  const char* args = " --analyses floor --floor-points 3 --scenario horizontal";
  const Result r1 = run(std::string("--out f1 --jobs 1") + args);
  ASSERT_EQ(r1.code, 0) << r1.err;
  const Result r2 = run(std::string("--out f2 --jobs 2") + args);
  ASSERT_EQ(r2.code, 0) << r2.err;
  for (const char* f : {"floor.json", "floor_grid.csv"})
    EXPECT_EQ(read_file(dir_ / "f1" / f), read_file(dir_ / "f2" / f)) << f;
  // The summary line: the box best of the horizontal channels is their drag floor -0.1/1.3.
  EXPECT_NE(r1.out.find("floor: best slowest mode over the gain box x -0.07692307692 1/s (drag floor "
                        "-0.07692307692), z -0.1153846154 1/s"),
            std::string::npos)
      << r1.out;
  const std::string fj = read_file(dir_ / "f1/floor.json");
  EXPECT_NEAR(json_numbers(fj, "floor_s").at(0), 13.0 * std::log(80.0), 1e-9);  // 4 m to 5 cm at 1/13 per s
  const std::vector<double> ratios = json_numbers(fj, "ratio_to_drag_floor");
  ASSERT_EQ(ratios.size(), 3u);
  for (const double q : ratios) EXPECT_NEAR(q, 1.0, 1e-9);

  // 2 planes x 3 x 3 over the search bounds; a row's flight is the base flight with its gains,
  // and its closed-form columns are the roots of the quartic and the quadratic.
  const Csv g = read_csv(dir_ / "f1/floor_grid.csv");
  ASSERT_EQ(g.rows.size(), 18u);
  EXPECT_EQ(g.rows[0][g.col("plane")], "C1-mu");
  EXPECT_EQ(g.rows[9][g.col("plane")], "C2-l2");
  EXPECT_EQ(g.rows[0][g.col("x")], "0.2");
  EXPECT_EQ(g.rows[8][g.col("y")], "10");
  const std::size_t k = 13;  // C2-l2: C2 = sqrt(0.001 x 0.5), l2 = sqrt(2 x 2000)
  const auto& row = g.rows[k];
  Config c;
  apply_scenario(c, "horizontal");
  set_param(c, "gains.C2", row[g.col("x")]);
  set_param(c, "gains.l2", row[g.col("y")]);
  const Summary s = run_flight(c);
  EXPECT_EQ(row[g.col("status")], to_string(s.status));
  EXPECT_EQ(row[g.col("time_to_target")], s.time_to_target ? csv_number(*s.time_to_target) : "");
  // The closed-form columns against the finite-difference hover Jacobian of the same gains: the
  // slowest channel is the spectral abscissa (the yaw pair is faster).
  const double slowest = std::max({std::stod(row[g.col("abscissa_x")]), std::stod(row[g.col("abscissa_y")]),
                                   std::stod(row[g.col("abscissa_z")])});
  EXPECT_NEAR(slowest, spectrum(hover_jacobian(c)).abscissa, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Largest stable step
// ---------------------------------------------------------------------------------------------

/// Keeps the position of the last recorded row (the final state).
class LastPosition final : public TrajectorySink {
 public:
  void row(const FlightSample& s) override { q_final = q(s.x); }
  Vec3 q_final = Vec3::Zero();
};

TEST_F(stability_command, StepBracketsAreTightAndTheirEndsPassAndFailTheCriterion) {
  const Result r = run("--out run --analyses dt --schemes lie-euler,rkmk2,rkmk45 --dt-tol 0.05");
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv m = read_csv(dir_ / "run/max_dt.csv");
  ASSERT_EQ(m.rows.size(), 3u);
  EXPECT_EQ(m.header[0], "scheme");
  EXPECT_EQ(m.header[1], "dt_stable");
  EXPECT_EQ(m.header[2], "dt_unstable");
  EXPECT_EQ(m.header[3], "criterion");
  EXPECT_EQ(m.rows[2][0], "rkmk45");
  EXPECT_EQ(m.rows[2][1], "n/a (adaptive)");

  // The criterion, independently: the reference is rkmk4 at sim.dt / 16 of the base.
  Config base;
  apply_scenario(base, "horizontal");
  const auto final_q = [](const Config& c, Summary& s) {
    LastPosition sink;
    s = run_flight(c, &sink);
    return sink.q_final;
  };
  Config rc = base;
  rc.sim.integrator = "rkmk4";
  rc.sim.dt = base.sim.dt / 16;
  Summary rs;
  const Vec3 q_ref = final_q(rc, rs);
  ASSERT_EQ(rs.status, FlightStatus::ok);
  const auto passes = [&](const std::string& scheme, double dt) {
    Config c = base;
    c.sim.integrator = scheme;
    c.sim.dt = dt;
    Summary s;
    const Vec3 qf = final_q(c, s);
    return s.status == FlightStatus::ok && s.time_to_target.has_value() && (qf - q_ref).norm() <= 0.05;
  };
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& row = m.rows[i];
    const double lo = std::stod(row[1]), hi = std::stod(row[2]);
    EXPECT_LT(lo, hi) << row[0];
    EXPECT_LE((hi - lo) / lo, 0.01 + 1e-12) << row[0];
    EXPECT_GE(lo, base.sim.dt) << row[0];
    EXPECT_TRUE(passes(row[0], lo)) << row[0] << " at " << row[1];
    EXPECT_FALSE(passes(row[0], hi)) << row[0] << " at " << row[2];
  }
  // Lie-Euler's bound is near the linear one for the attitude pair -mu/2 +- i sqrt(C1 - mu^2/4):
  // |1 + h lambda| < 1 iff h < mu / C1 = 0.125 s (default gains).
  EXPECT_NEAR(std::stod(m.rows[0][1]), 0.125, 0.02);
}

TEST_F(stability_command, EachFixedSchemesPredictedStepSitsBesideItsBracketAndInTheSummary) {
  const Result r = run("--out run --analyses dt --schemes lie-euler,rkmk45 --dt-tol 0.05");
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv m = read_csv(dir_ / "run/max_dt.csv");
  ASSERT_EQ(m.header.size(), 11u);
  EXPECT_EQ(m.header[8], "predicted_max_dt");
  EXPECT_EQ(m.header[9], "predicted_rho");
  EXPECT_EQ(m.header[10], "predicted_note");
  ASSERT_EQ(m.rows.size(), 2u);
  const auto& le = m.rows[0];
  // Lie-Euler's step map at hover is I + hA: the attitude pair -mu/2 +- i sqrt(C1 - mu^2/4)
  // leaves the unit disc at h = mu / C1 = 0.125 s (default gains), unless another mode of A
  // leaves it earlier; the bisection found its flight limit within 5 % of it.
  const double predicted = std::stod(le[8]);
  EXPECT_LE(predicted, 0.125 * (1 + 1e-3));
  EXPECT_NEAR(predicted / std::stod(le[1]), 1.0, 0.05);
  const double rho = std::stod(le[9]);
  EXPECT_LT(rho, 1.0);
  EXPECT_GT(rho, 0.99);  // bisected to dt-rel: the radius just below the crossing
  EXPECT_EQ(le[10], "");  // they agree: no explanation needed
  EXPECT_NE(r.out.find("max dt lie-euler: [" + le[1] + ", " + le[2] + "] s, predicted " + le[8] + " s"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(m.rows[1][8], "");  // adaptive: no step limit to predict
}

TEST_F(stability_command, RateRowsBracketThePeriodBesideThePredictionAndTheirEndsPassAndFail) {
  const Result r = run("--out run --analyses rate --variants double-varp/world");
  ASSERT_EQ(r.code, 0) << r.err;
  const Csv m = read_csv(dir_ / "run/rate.csv");
  const std::vector<std::string> columns{"variant", "delay", "delay_s", "period_stable", "period_unstable",
                                         "criterion", "failure_unstable", "trials", "predicted_period",
                                         "predicted_rho", "note"};
  EXPECT_EQ(m.header, columns);
  ASSERT_EQ(m.rows.size(), 2u);  // no delay, one period; controller.delay is not set
  EXPECT_EQ(m.rows[0][1], "none");
  EXPECT_EQ(m.rows[1][1], "one-period");
  Config base;
  apply_scenario(base, "horizontal");
  const studies::ControllerVariant world = studies::default_variants().front();
  for (const auto& row : m.rows) {
    const double lo = std::stod(row[3]), hi = std::stod(row[4]);
    EXPECT_LT(lo, hi) << row[1];
    EXPECT_LE((hi - lo) / lo, 0.01 + 1e-12) << row[1];
    const double d = row[1] == "none" ? 0.0 : 1.0;  // the delay in periods
    EXPECT_TRUE(studies::rate_trial(studies::rate_config(base, world, lo, d * lo, base.sim.dt)).pass) << row[1];
    EXPECT_FALSE(studies::rate_trial(studies::rate_config(base, world, hi, d * hi, base.sim.dt)).pass) << row[1];
    const double rho = std::stod(row[9]);
    EXPECT_LT(rho, 1.0);
    EXPECT_GT(rho, 0.95);
    // The linear limit at hover is the flights' limit on the default scenario (the target: 5 %).
    EXPECT_NEAR(std::stod(row[8]) / lo, 1.0, 0.05) << row[1];
    EXPECT_EQ(row[10], "") << row[1];
    EXPECT_NE(r.out.find("control period double-varp/world, " +
                         std::string(row[1] == "none" ? "no delay" : "one-period delay") + ": [" + row[3] + ", " +
                         row[4] + "] s, predicted " + row[8] + " s"),
              std::string::npos)
        << r.out;
  }
  // A delay of one period halves the largest stable period at least (the integrator's 2/k -> 1/k).
  EXPECT_LT(std::stod(m.rows[1][8]), 0.75 * std::stod(m.rows[0][8]));
}

// ---------------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------------

TEST_F(stability_command, BadOptionsExitTwoNamingTheOptionAndLeaveNoOutput) {
  struct Bad {
    std::string args, message;
  };
  const std::vector<Bad> cases{
      {"--analyses hover,foo", "--analyses: unknown analysis 'foo' (valid: hover, drag, dt, gains, basin, floor, rate, traps)"},
      {"--analyses rate --rate-rel 0", "--rate-rel: must be in (0, 1], got 0"},
      {"--analyses rate --rate-cap -1", "--rate-cap: must be 0 (min(2 s, sim.tf/10)) or positive, got -1"},
      {"--analyses rate --rate-cap 0.001", "--rate-cap: the cap 0.001 s must lie in [sim.dt, sim.tf]"},
      {"--analyses rate --rate-dt 0.02", "--rate-dt: the flights' step 0.02 s must not exceed the first period tried"},
      {"--analyses floor --floor-points 1", "--floor-points: must be in [2, 201], got 1"},
      {"--analyses hover,floor --vehicle.drag=0.1,0,0.15",
       "--analyses: floor needs vehicle.drag > 0 in every axis, got 0.1,0,0.15"},
      {"--analyses gains --x gains.C1=8:1:8", "--x: reversed range '8:1:8'"},
      {"--analyses gains --x gains.nope=1:8:8", "--x: unknown parameter 'gains.nope'"},
      {"--analyses gains --y controller.tau2_frame=0:1:2", "--y: 'controller.tau2_frame' is not a numeric parameter"},
      {"--analyses drag --drag-sweep 0:0.2", "--drag-sweep: expected 'LO:HI:N'"},
      {"--analyses hover --variants double-varp/world,double-varp-dampd",
       "--variants: unknown variant 'double-varp-dampd' (valid: double-varp/world, double-varp/body, "
       "double-varp-damped, so3-varp-full, geometric-se3, all)"},
  };
  for (const auto& c : cases) {
    const Result r = run("--out run " + c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find("varp stability: " + c.message), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_TRUE(entries_starting_with("run").empty()) << c.args << ": leftover " << entries_starting_with("run").front();
  }
}

}  // namespace
}  // namespace varp
