// The control laws of controller.law (lib/include/varp/laws.hpp, geometric_se3.hpp):
//  - double-varp through the new plant machinery is DoubleVarpLoop (eq. 68) bit for bit;
//  - so3-varp-full with kappa = 0 and the reference started at the drone is double-varp exactly
//    (the paper's simplification of eq. 36 to eq. 37), and with a disturbance kappa pulls the
//    drone back to its reference;
//  - double-varp-damped is linearly stable at hover without drag, where the paper's law is not;
//  - geometric-se3 reaches hover from the catalog's favourable conditions and recovers from a
//    90 deg initial tilt.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/linearize.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/law_factories.hpp"
#include "varp/sim/system.hpp"
#include "varp/sim/system_model.hpp"
#include "varp/loops/double_varp_loop.hpp"
#include "varp/integrators/registry.hpp"

namespace varp {
namespace {

class AllRows final : public TrajectorySink {
 public:
  void row(const FlightSample& s) override { rows.push_back(s); }
  std::vector<FlightSample> rows;
};

std::vector<FlightSample> flight_rows(const Config& c, Summary* sum = nullptr) {
  AllRows r;
  const Summary s = run_flight(c, &r);
  if (sum) *sum = s;
  return r.rows;
}

void expect_identical_rows(const std::vector<FlightSample>& a, const std::vector<FlightSample>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].t, b[k].t);
    for (int i = 0; i < 9; ++i) ASSERT_EQ(a[k].x.R(i / 3, i % 3), b[k].x.R(i / 3, i % 3)) << "t = " << a[k].t;
    for (int i = 0; i < 9; ++i) ASSERT_EQ(a[k].x.x[i], b[k].x.x[i]) << "t = " << a[k].t << " i = " << i;
  }
}

// IdealLoop<VarpLaw> with kv = 0 and the model equal to the vehicle evaluates eq. (68) with the
// same expressions as DoubleVarpLoop: integrated with the same scheme, the states are equal bit
// for bit (both frames of tau_2, with impulses and target shifts).
TEST(LawDoubleVarp, TheIdealPlantIsDoubleVarpLoopBitForBit) {
  for (const char* name : {"impulse-double", "shift-random-2", "below-random"}) {
    for (const Tau2Frame frame : {Tau2Frame::world, Tau2Frame::body}) {
      Config c = scenario_config(name);
      c.controller.tau2_frame = frame;
      c.sim.tf = 30.0;
      DoubleVarpLoop ref = make_double_varp_loop(c);
      State xr = initial_state(c);
      auto sys = make_ideal_loop(c, make_double_varp_law(c));
      auto xs = sys.initial(initial_state(c));
      ASSERT_TRUE(sys.exact_model);
      IntegratorOptions o = integrator_options(c.sim);
      run_scheme<Rkmk4>(ref, xr, 0.0, c.sim.tf, o, NullObserver{});
      run_scheme<Rkmk4>(sys, xs, 0.0, c.sim.tf, o, NullObserver{});
      EXPECT_EQ(xr.R, xs.R) << name;
      EXPECT_EQ(xr.x, xs.x) << name;
    }
  }
}

// eq. (36) -> eq. (37): with kappa = 0 and the reference system started at the drone's state
// (e = 0, W_m = W), the reference's rates are the drone's, e stays exactly 0 and R_m = R_s: the
// flight is double-varp's bit for bit (ideal plant; lie-euler and rkmk4).
TEST(LawSo3VarpFull, KappaZeroAndIdenticalInitialStatesReproduceDoubleVarpExactly) {
  for (const char* scheme : {"lie-euler", "rkmk4"}) {
    Config c = scenario_config("above-random");
    c.sim.integrator = scheme;
    const auto a = flight_rows(c);
    c.controller.law = "so3-varp-full";
    c.gains.kappa = 0.0;
    const auto b = flight_rows(c);
    expect_identical_rows(a, b);
  }
}

// What eq. (36) is: its error feedback kappa Log(R_s^T R_m) acts on the attitude error only, so the
// drone's error to its reference is an undamped oscillator e'' = -kappa e (dynamics replacement
// aligns the accelerations, nothing damps a velocity error). At hover on the ideal plant the
// loop's Jacobian (15 x 15: the reference system's e and W_m join) has the eigenvalues
// +-i sqrt(kappa) of that oscillator, and its spectral abscissa is 0 (to finite-difference
// accuracy) where double-varp's is the drag-limited -0.075. (On the rotors plant with motor lag
// the oscillator grows at about kappa motor_tau / 2: README "Controller variants".)
TEST(LawSo3VarpFull, TheReferenceErrorIsAnUndampedOscillatorAtSqrtKappa) {
  for (const double kappa : {1.0, 4.0}) {
    Config c;
    c.controller.law = "so3-varp-full";
    c.gains.kappa = kappa;
    const auto sys = make_system(c);
    EXPECT_EQ(sys->dim(), 15);
    const Spectrum sp = spectrum(sys->jacobian(sys->hover_state(c.target.q), 0.0, kJacobianStep));
    int found = 0;
    for (const auto& l : sp.eigenvalues)
      if (std::abs(l.real()) < 1e-6 && std::abs(std::abs(l.imag()) - std::sqrt(kappa)) < 1e-6) ++found;
    EXPECT_GE(found, 2) << "kappa " << kappa;
    EXPECT_NEAR(sp.abscissa, 0.0, 1e-6) << "kappa " << kappa;
  }
}

// docs/studies/stability.md: at hover without drag the paper's law has a positive spectral abscissa
// (the horizontal channel s^4 + mu s^3 + C1 s^2 + C2 g (kv s + 1) has no s term at kv = 0). The
// damped law's velocity term supplies it: with the defaults (kv = 4 s) the quartic's roots have
// real parts <= -0.099 and the vertical channel s^2 + g C_eta kv s + g C_eta is overdamped. Checked
// with the stability study's Jacobian (lie_jacobian of lie_jacobian.hpp, central differences in local
// coordinates) of the ideal loop at hover: abscissa > +1e-3 for double-varp, < -0.05 for the
// damped law, and the damped abscissa is the quartic's (-0.0989) to 1e-6.
TEST(LawDamped, IsLinearlyStableAtHoverWithoutDragWhereThePapersLawIsNot) {
  const auto abscissa = [](const std::string& law) {
    Config c;
    c.controller.law = law;
    c.vehicle.drag = Vec3::Zero();
    c.target.q = Vec3(1.0, 2.0, 3.0);
    const auto sys = make_system(c);
    return spectrum(sys->jacobian(sys->hover_state(c.target.q), 0.0, kJacobianStep)).abscissa;
  };
  const double paper = abscissa("double-varp"), damped = abscissa("double-varp-damped");
  std::printf("spectral abscissa at hover, Gamma = 0: double-varp %+.5f, double-varp-damped %+.5f\n", paper, damped);
  EXPECT_GT(paper, 1e-3);
  EXPECT_LT(damped, -0.05);
  // The horizontal quartic's rightmost root at the defaults (mu 0.5, C1 4, C2 0.02, kv 4, g 9.81),
  // by bisection on the Routh-Hurwitz conditions of the shifted polynomial: -0.0989.
  const Gains g;
  const double k = g.C2 * 9.81;
  const auto hurwitz_shifted = [&](double a) {  // are all roots of p(s - a) in the left half-plane?
    // p(s) = s^4 + mu s^3 + C1 s^2 + k kv s + k; p(s - a) coefficients:
    const double c3 = g.mu - 4 * a, c2 = g.C1 - 3 * g.mu * a + 6 * a * a,
                 c1 = k * g.kv - 2 * g.C1 * a + 3 * g.mu * a * a - 4 * a * a * a,
                 c0 = k - k * g.kv * a + g.C1 * a * a - g.mu * a * a * a + a * a * a * a;
    return c3 > 0 && c2 > 0 && c1 > 0 && c0 > 0 && c3 * c2 > c1 && c3 * c2 * c1 > c1 * c1 + c3 * c3 * c0;
  };
  // The abscissa is the smallest sigma with every root of p(s + sigma) in the left half-plane:
  // in (lo, hi) = (-1, 0) (p(s) itself is Hurwitz, p(s - 1) is not).
  double lo = -1.0, hi = 0.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (hurwitz_shifted(-mid) ? hi : lo) = mid;
  }
  std::printf("horizontal quartic's abscissa %.6f\n", hi);
  EXPECT_NEAR(damped, hi, 1e-6);
}

// The damped law still flies the catalog's favourable scenarios to their targets (ideal plant).
TEST(LawDamped, ReachesTheFavourableScenariosTargets) {
  for (const char* name : {"above", "below", "horizontal", "vertical"}) {
    Config c = scenario_config(name);
    c.controller.law = "double-varp-damped";
    const Summary s = run_flight(c);
    std::printf("double-varp-damped %-10s status %s time to target %s\n", name, to_string(s.status),
                s.time_to_target ? std::to_string(*s.time_to_target).c_str() : "never");
    EXPECT_TRUE(s.met_target()) << name << ": " << s.reason;
  }
}

// Lee et al.'s controller from the favourable conditions of the catalog (at rest, level, at the
// origin) on the rotors plant with the default band (instantaneous motors, and first-order motors
// with physical spins): it settles on every target well within the scenario's final time, with
// rotor speeds inside the band for most of the flight.
TEST(LawGeometricSe3, ReachesHoverFromTheCatalogsFavourableConditions) {
  for (const char* name : {"above", "below", "horizontal", "vertical"}) {
    for (const double motor_tau : {0.0, 0.05}) {
      Config c = scenario_config(name);
      c.controller.law = "geometric-se3";
      c.controller.plant = "rotors";
      c.vehicle.motor_tau = motor_tau;
      c.vehicle.rotor_spin = RotorSpin::physical;
      const Summary s = run_flight(c);
      std::printf("geometric-se3 %-10s motor_tau %.2f: time to target %s, max tilt %.3g deg, saturation %.3g s\n",
                  name, motor_tau, s.time_to_target ? std::to_string(*s.time_to_target).c_str() : "never",
                  s.max_tilt_deg, s.max_saturation_time());
      ASSERT_TRUE(s.met_target()) << name << ": " << s.reason;
      EXPECT_LT(*s.time_to_target, 0.5 * c.sim.tf) << name;
      EXPECT_LT(s.final_distance, 0.01) << name;
    }
  }
}

// The property the geometric controller is known for (Lee et al.: almost-global attractiveness of
// the attitude loop): from a 90 deg initial roll, at rest, it rights itself and returns to the
// target, through the rotor band (saturating on the way). The paper's law has no thrust there
// (eq. 52 needs R33 > 0) and cannot be started from that attitude.
TEST(LawGeometricSe3, RecoversFromANinetyDegreeInitialTilt) {
  for (const double motor_tau : {0.0, 0.05}) {
    Config c;
    c.controller.law = "geometric-se3";
    c.controller.plant = "rotors";
    c.vehicle.motor_tau = motor_tau;
    c.vehicle.rotor_spin = RotorSpin::physical;
    c.init.rotvec = Vec3(so3::kPi / 2.0, 0.0, 0.0);
    c.target.q = Vec3::Zero();
    c.sim.tf = 30.0;
    c.sim.record_every = 1;
    AllRows rows;
    const Summary s = run_flight(c, &rows);
    ASSERT_EQ(s.status, FlightStatus::ok) << s.reason;
    std::printf("90 deg tilt, motor_tau %.2f: time to target %s, lowest point %.3g m, saturation %.3g s\n",
                motor_tau, s.time_to_target ? std::to_string(*s.time_to_target).c_str() : "never",
                [&] {
                  double z = 0.0;
                  for (const auto& r : rows.rows) z = std::min(z, q(r.x).z());
                  return z;
                }(),
                s.max_saturation_time());
    EXPECT_NEAR(rows.rows.front().tilt_deg, 90.0, 1e-9);
    EXPECT_TRUE(s.met_target());
    EXPECT_LT(rows.rows.back().tilt_deg, 1.0);
    EXPECT_GT(s.max_saturation_time(), 0.0);  // the righting torque saturates the band
  }
}

// Lee et al.'s e_R and the force direction: at a desired attitude e_R = 0; the hover command is the
// weight along e_z and no torque.
TEST(LawGeometricSe3, HoverCommandIsTheWeightAndNoTorque) {
  const Se3Gains k;
  const Vec3 J(7.5e-3, 7.5e-3, 1.3e-2);
  const Se3Command h = se3_command(k, 0.65, 9.81, J, Mat3::Identity(), Vec3::Zero(), Vec3(1, 2, 3),
                                   Vec3::Zero(), Vec3(1, 2, 3));
  EXPECT_NEAR(h.f, 0.65 * 9.81, 1e-12);
  EXPECT_LT(h.M.norm(), 1e-15);
  EXPECT_LT((h.Rd - Mat3::Identity()).norm(), 1e-15);
  // A small roll error phi: e_R = (phi, 0, 0) to first order, M = -kR e_R.
  const double phi = 1e-4;
  const Se3Command r = se3_command(k, 0.65, 9.81, J, so3::Exp(Vec3(phi, 0, 0)), Vec3::Zero(), Vec3::Zero(),
                                   Vec3::Zero(), Vec3::Zero());
  EXPECT_NEAR(r.eR.x(), phi, 1e-11);
  EXPECT_NEAR(r.M.x(), -k.kR * phi, 1e-11);
  EXPECT_NEAR(r.f, 0.65 * 9.81 * std::cos(phi), 1e-12);
}

}  // namespace
}  // namespace varp
