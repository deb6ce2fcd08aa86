// The rotors plant (controller.plant = rotors, lib/include/varp/plant_loop.hpp): the allocation,
// the rotor band, the motors and eq. (26) in the loop, against the idealised plant.
//  - With a wide band, instantaneous motors and no model mismatch the rotors plant is the ideal
//    one (the paper's dynamics-replacement claim, eq. 69 into eq. 26 gives eq. 68) on every
//    catalog scenario.
//  - A band too narrow for a manoeuvre saturates: saturation time > 0, realised torque and thrust
//    below the command; a band that excludes hover is refused at start.
//  - First-order motors with a small time constant approach instantaneous ones.
//  - Every integration scheme runs on the 13-dimensional state with motors; rkmk4 converges at
//    order 4 on it.
//  - A model mismatch (the controller's mass 10 % high) leaves the steady vertical offset the
//    throttle law predicts.
//  - Bad input is refused with a message naming the option.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "run_varp.hpp"
#include "varp/sim/law_factories.hpp"
#include "varp/sim/system.hpp"
#include "varp/sim/system_model.hpp"
#include "varp/integrators/registry.hpp"

namespace varp {
namespace {

/// Keeps every recorded row (or the last one only).
class Rows final : public TrajectorySink {
 public:
  explicit Rows(bool keep_all = false) : all_(keep_all) {}
  void row(const FlightSample& s) override {
    if (all_ || rows.empty())
      rows.push_back(s);
    else
      rows.back() = s;
  }
  const FlightSample& last() const { return rows.back(); }
  std::vector<FlightSample> rows;

 private:
  bool all_;
};

/// Largest difference between two physical states: position (m), velocity (m/s), attitude (rad),
/// angular velocity (rad/s), as one number.
double state_difference(const State& a, const State& b) {
  return std::max({(q(a) - q(b)).norm(), (v(a) - v(b)).norm(), so3::angle(a.R.transpose() * b.R),
                   (W(a) - W(b)).norm()});
}

void wide_band(Config& c) {
  c.vehicle.w_min = 0.0;
  c.vehicle.w_max = 1e5;
}

// ---------------------------------------------------------------------------------------------
// rotors = ideal
// ---------------------------------------------------------------------------------------------

class RotorsEqualIdeal : public ::testing::TestWithParam<std::string> {};

// With w in [0, 1e5] rad/s, motor_tau = 0 and model = vehicle, the rotors plant is eq. (68): the
// allocation inverts the rotor torque and thrust of eq. (26) exactly, the controller's h is that of
// the applied speeds, so eq. (69)'s -h x W cancels eq. (26)'s h x W, and betadot = 0 in both
// (instantaneous motors). The two flights then differ only by round-off (the Sylvester form of
// eq. 26 against the vector form of eq. 69; the allocation's divisions): measured <= 1e-11 m on
// the catalog with rkmk4 at dt = 0.005 s. The brief's tolerance, 1e-6 m, is the accuracy of the
// integration itself (rkmk4 at this step), far above that: a systematic difference (a missing
// term, a sign) would show at 1e-3 m or more.
TEST_P(RotorsEqualIdeal, WithAWideBandInstantaneousMotorsAndNoMismatchToIntegrationAccuracy) {
  Config c = scenario_config(GetParam());
  c.sim.integrator = "rkmk4";
  c.sim.dt = 0.005;
  Rows ideal, rotors;
  const Summary si = run_flight(c, &ideal);
  c.controller.plant = "rotors";
  c.vehicle.motor_tau = 0.0;
  wide_band(c);
  const Summary sr = run_flight(c, &rotors);
  ASSERT_EQ(si.status, FlightStatus::ok) << si.reason;
  ASSERT_EQ(sr.status, FlightStatus::ok) << sr.reason;
  const double d = state_difference(ideal.last().x, rotors.last().x);
  std::printf("%-24s rotors - ideal at tf: %.3g (position %.3g m); max torque error %.3g N m, rotors w in [%.1f, %.1f]\n",
              GetParam().c_str(), d, (q(ideal.last().x) - q(rotors.last().x)).norm(), sr.max_torque_error,
              sr.min_rotor_speed, sr.max_rotor_speed);
  EXPECT_LT(d, 1e-6);
  EXPECT_EQ(sr.max_saturation_time(), 0.0);
  EXPECT_LT(sr.max_torque_error, 1e-12);  // N m; torques are ~1e-2 N m
  EXPECT_EQ(si.time_to_target.has_value(), sr.time_to_target.has_value());
}

std::vector<std::string> catalog_names() {
  std::vector<std::string> v;
  for (const auto& s : scenario_catalog()) v.push_back(s.name);
  return v;
}

INSTANTIATE_TEST_SUITE_P(catalog, RotorsEqualIdeal, ::testing::ValuesIn(catalog_names()),
                         [](const auto& tp) {
                           std::string n = tp.param;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

// ---------------------------------------------------------------------------------------------
// Saturation
// ---------------------------------------------------------------------------------------------

// `above` climbs 3 m: the throttle exp(C_eta eps_z) = 1.35 asks sqrt(1.35) w_ss = 371 rad/s of
// every rotor at the start. With w_max = 340 rad/s (hover 319.2 is inside) the command is clipped:
// the realised thrust is below the commanded one while all four rotors are clipped at w_max, and
// the realised torque is then 0, below a command that is not.
TEST(RotorSaturation, ABandTooNarrowForTheManoeuvreSaturatesAndRealisesLessThanTheCommand) {
  Config c = scenario_config("above");
  c.controller.plant = "rotors";
  c.vehicle.motor_tau = 0.0;
  c.vehicle.w_max = 340.0;
  c.sim.record_every = 1;
  Rows rows(true);
  const Summary s = run_flight(c, &rows);
  ASSERT_EQ(s.status, FlightStatus::ok) << s.reason;
  std::printf("saturation time per rotor [%.3g %.3g %.3g %.3g] s, max torque error %.3g N m, max thrust error %.3g N\n",
              s.saturation_time[0], s.saturation_time[1], s.saturation_time[2], s.saturation_time[3],
              s.max_torque_error, s.max_thrust_error);
  for (int i = 0; i < 4; ++i) EXPECT_GT(s.saturation_time[static_cast<std::size_t>(i)], 1.0) << "rotor " << i + 1;
  EXPECT_GT(s.max_thrust_error, 0.1);  // N (weight 6.4 N)
  EXPECT_GT(s.max_torque_error, 0.0);
  std::size_t all_high = 0, torque_below = 0;
  for (const auto& r : rows.rows) {
    if (!(r.saturated[0] && r.saturated[1] && r.saturated[2] && r.saturated[3])) continue;
    ++all_high;
    EXPECT_LT(r.thrust_real, r.thrust_cmd) << "t = " << r.t;
    EXPECT_LE(r.rpm.maxCoeff(), rad_to_rpm(c.vehicle.w_max) * (1 + 1e-12)) << "t = " << r.t;
    torque_below += r.net_real.norm() < r.net_cmd.norm();
  }
  EXPECT_GT(all_high, 100u);                   // > 1 s at dt = 0.01
  EXPECT_GE(torque_below, all_high * 9 / 10);  // where the command is not exactly 0
  // The ideal plant reports the same allocation as unrealizable, and applies it anyway.
  c.controller.plant = "ideal";
  const Summary si = run_flight(c);
  EXPECT_FALSE(si.realizable);
  EXPECT_GT(si.max_saturation_time(), 1.0);
  EXPECT_EQ(si.max_torque_error, 0.0);
}

class RotorsCommand : public testing_support::VarpCommandTest {};

TEST_F(RotorsCommand, ABandThatExcludesHoverIsRejectedAtStartWithAClearMessage) {
  const auto r = run("simulate --scenario horizontal --controller.plant=rotors --vehicle.w_max=300 --out run");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--vehicle.w_max: the band [w_min, w_max] = [100, 300] rad/s excludes the hover "
                       "speed 319.2 rad/s"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("run")));
}

TEST_F(RotorsCommand, SimulateWritesThePlantMetricsInTheSummary) {
  const auto r = run("simulate --scenario above --controller.plant=rotors --vehicle.w_max=340 --sim.tf=20 --out run");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string j = file("run/summary.json");
  for (const char* k : {"\"plant\": \"rotors\"", "\"law\": \"double-varp\"", "\"saturation_time\": [",
                        "\"max_saturation_time\"", "\"max_torque_error\"", "\"met_target\": false"})
    EXPECT_NE(j.find(k), std::string::npos) << k << "\n" << j;
}

// ---------------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------------

std::string validation_error(const std::vector<std::pair<std::string, std::string>>& set) {
  Config c;
  for (const auto& [k, v] : set) set_param(c, k, v);
  try {
    validate(c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(PlantInput, BadValuesAreRejectedWithAMessageNamingTheOption) {
  EXPECT_EQ(validation_error({{"vehicle.w_min", "400"}, {"vehicle.w_max", "350"}})
                .rfind("--vehicle.w_max: must be finite and exceed vehicle.w_min = 400, got 350", 0),
            0u);
  EXPECT_EQ(validation_error({{"vehicle.motor_tau", "-0.01"}})
                .rfind("--vehicle.motor_tau: must be non-negative and finite, got -0.01", 0),
            0u);
  const std::string law = validation_error({{"controller.law", "pid"}});
  EXPECT_EQ(law.rfind("--controller.law: unknown control law 'pid' (valid: double-varp, "
                      "double-varp-damped, so3-varp-full, geometric-se3)", 0),
            0u)
      << law;
  EXPECT_EQ(validation_error({{"gains.kappa", "-1"}}).rfind("--gains.kappa: must be non-negative", 0), 0u);
  EXPECT_EQ(validation_error({{"gains.kv", "-1"}}).rfind("--gains.kv: must be non-negative", 0), 0u);
  EXPECT_EQ(validation_error({{"controller.plant", "wind"}})
                .rfind("--controller.plant: unknown plant 'wind' (valid: ideal, rotors)", 0),
            0u);
  EXPECT_EQ(validation_error({{"model.mass", "0"}}).rfind("--model.mass: must be positive", 0), 0u);
  EXPECT_EQ(validation_error({{"model.drag", "0,-1,0"}}).rfind("--model.drag: components must be non-negative", 0), 0u);
  Config c;
  try {
    set_param(c, "vehicle.rotor_spin", "left");
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--vehicle.rotor_spin: expected paper or physical", 0), 0u) << e.what();
  }
  EXPECT_EQ(validation_error({}), "");
}

// ---------------------------------------------------------------------------------------------
// Model parameters: unset = the vehicle's
// ---------------------------------------------------------------------------------------------

TEST(ModelParameters, UnsetFollowTheVehicleAndASetOneIsAMismatch) {
  Config c;
  set_param(c, "vehicle.mass", "0.7");
  EXPECT_EQ(model_vehicle(c.vehicle, c.model).mass, 0.7);
  EXPECT_TRUE(same_model(model_vehicle(c.vehicle, c.model), c.vehicle));
  EXPECT_EQ(get_param(c, "model.mass"), "");
  set_param(c, "model.mass", "0.75");
  EXPECT_EQ(model_vehicle(c.vehicle, c.model).mass, 0.75);
  EXPECT_EQ(c.vehicle.mass, 0.7);
  EXPECT_FALSE(same_model(model_vehicle(c.vehicle, c.model), c.vehicle));
  set_param(c, "model.mass", "");
  EXPECT_FALSE(c.model.mass.has_value());
  set_param(c, "model.drag", "0.2,0.2,0.3");
  EXPECT_EQ(model_vehicle(c.vehicle, c.model).drag, Vec3(0.2, 0.2, 0.3));
  EXPECT_EQ(get_param(c, "model.drag"), "0.2,0.2,0.3");
}

// The controller believes a mass 10 % above the vehicle's. Its throttle law eta = exp(C_eta eps_z)
// with thrust eta M_model g / R33 balances the weight M g at eta = M / M_model, i.e. at
// eps_z = -ln(M_model / M) / C_eta = -0.953 m: the drone settles 0.953 m above the target, does not
// meet it, and the horizontal position is unaffected. Same on the rotors plant (the vertical
// channel's steady state does not depend on the plant).
TEST(ModelMismatch, ATenPercentMassErrorLeavesTheSteadyVerticalOffsetOfTheThrottleLaw) {
  for (const char* plant : {"ideal", "rotors"}) {
    Config c = scenario_config("above");
    c.controller.plant = plant;
    c.model.mass = 1.1 * c.vehicle.mass;
    c.sim.tf = 150.0;
    Rows rows;
    const Summary s = run_flight(c, &rows);
    ASSERT_EQ(s.status, FlightStatus::ok) << s.reason;
    const Vec3 off = q(rows.last().x) - c.target.q;
    const double expected = std::log(1.1) / c.gains.Ceta;
    std::printf("%s: steady offset (%.4g, %.4g, %.4g) m, predicted z %.4g m\n", plant, off.x(), off.y(),
                off.z(), expected);
    EXPECT_NEAR(off.z(), expected, 5e-3) << plant;
    EXPECT_LT(std::hypot(off.x(), off.y()), 0.05) << plant;
    EXPECT_FALSE(s.met_target());
    // Without the mismatch the same flight meets the target.
    c.model.mass.reset();
    EXPECT_TRUE(run_flight(c).met_target()) << plant;
  }
}

// ---------------------------------------------------------------------------------------------
// Motors
// ---------------------------------------------------------------------------------------------

/// Final state of cfg's flight.
State final_state(const Config& c) {
  Rows rows;
  const Summary s = run_flight(c, &rows);
  EXPECT_EQ(s.status, FlightStatus::ok) << s.reason;
  return rows.last().x;
}

// rotor_spin = physical: the controller's hdot is the motors' exact rate (consistent_hdot), so the
// rotor-inertia terms cancel as in the instantaneous model (where they are 0 in both), and the only
// difference left is the motor lag: the flights differ by O(motor_tau). A 10 s flight from random
// initial conditions (tilt, angular velocity, yaw rate: the rotor yaw sum moves), wide band, rkmk4
// at dt = 2.5e-4 s (below the explicit stability limit 2.8 motor_tau of the smallest motor_tau).
// Measured: the difference halves with motor_tau (0.14, 0.070, 0.035 at 4, 2, 1 ms: the lightly
// damped attitude loop, mu / (2 sqrt(C1)) = 0.125, carries the lag's effect over the 10 s);
// asserted: each halving of motor_tau shrinks it by at least 1.8 (first order), and at
// motor_tau = 1 ms it is below 0.05.
TEST(RotorMotors, SmallTimeConstantsApproachInstantaneousMotorsAtFirstOrder) {
  Config c = scenario_config("above-random");
  c.controller.plant = "rotors";
  c.vehicle.rotor_spin = RotorSpin::physical;
  wide_band(c);
  c.sim.integrator = "rkmk4";
  c.sim.dt = 2.5e-4;
  c.sim.tf = 10.0;
  c.sim.record_every = 1000;
  c.vehicle.motor_tau = 0.0;
  const State inst = final_state(c);
  std::vector<double> diff;
  for (const double tau : {4e-3, 2e-3, 1e-3}) {
    c.vehicle.motor_tau = tau;
    diff.push_back(state_difference(final_state(c), inst));
    std::printf("motor_tau %.0e s: |x - x_instantaneous| = %.3g\n", tau, diff.back());
  }
  for (std::size_t k = 1; k < diff.size(); ++k) EXPECT_GT(diff[k - 1] / diff[k], 1.8) << k;
  EXPECT_LT(diff.back(), 0.05);
}

// The same with eq. (26)'s signs (rotor_spin = paper): the controller cannot cancel the reaction
// torque consistently and leaves it out (plant_loop.hpp), and as motor_tau -> 0 the plant keeps a
// reaction torque J_R d/dt(-w1+w2-w3+w4) that the instantaneous model sets to 0. The difference then does not
// vanish with motor_tau: it levels off at the size of that term's effect. Asserted: it shrinks by
// less than half from motor_tau = 4 ms to 1 ms, and it is larger than the physical case's.
TEST(RotorMotors, WithThePapersSpinSignsTheReactionTorqueKeepsThemApart) {
  Config c = scenario_config("above-random");
  c.controller.plant = "rotors";
  c.vehicle.rotor_spin = RotorSpin::paper;
  wide_band(c);
  c.sim.integrator = "rkmk4";
  c.sim.dt = 2.5e-4;
  c.sim.tf = 10.0;
  c.sim.record_every = 1000;
  c.vehicle.motor_tau = 0.0;
  const State inst = final_state(c);
  c.vehicle.motor_tau = 4e-3;
  const double d4 = state_difference(final_state(c), inst);
  c.vehicle.motor_tau = 1e-3;
  const double d1 = state_difference(final_state(c), inst);
  c.vehicle.rotor_spin = RotorSpin::physical;
  const double d1_physical = state_difference(final_state(c), inst);
  std::printf("paper spin: motor_tau 4 ms %.3g, 1 ms %.3g; physical spin 1 ms %.3g\n", d4, d1, d1_physical);
  EXPECT_GT(d1, 0.5 * d4);
  EXPECT_GT(d1, 2.0 * d1_physical);
}

// ---------------------------------------------------------------------------------------------
// Schemes on the rotors plant
// ---------------------------------------------------------------------------------------------

/// A 2 s flight from random initial conditions on the rotors plant with motors (state dimension
/// 13), wide band (smooth: nothing clips), physical spins.
Config motor_flight() {
  Config c = scenario_config("above-random");
  c.controller.plant = "rotors";
  c.vehicle.rotor_spin = RotorSpin::physical;
  c.vehicle.motor_tau = 0.05;
  wide_band(c);
  c.sim.tf = 2.0;
  return c;
}

// Every scheme of the registry integrates the 13-dimensional rotors loop (fixed-step ones at
// dt = 0.005 s, adaptive ones at their default tolerances) close to an rkmk4 reference at
// dt = 1e-4 s: within 0.05 (m, rad, m/s, rad/s) for the first-order schemes (measured 0.027),
// within 2e-4 for the others (measured: rkmk2 4.8e-5, rkmk4-bad-weights 1e-5, the rest <= 1e-7).
TEST(RotorSchemes, EverySchemeRunsOnThe13DimensionalStateWithMotors) {
  Config c = motor_flight();
  const int dim = make_system(c)->dim();
  EXPECT_EQ(dim, 13);  // R and [W, q, v, 4 motor speeds]
  c.sim.integrator = "rkmk4";
  c.sim.dt = 1e-4;
  const State ref = final_state(c);
  for (const auto& scheme : scheme_names()) {
    Config s = motor_flight();
    s.sim.integrator = scheme;
    s.sim.dt = 0.005;
    Rows rows;
    const Summary sum = run_flight(s, &rows);
    ASSERT_EQ(sum.status, FlightStatus::ok) << scheme << ": " << sum.reason;
    EXPECT_EQ(sum.t_end, 2.0) << scheme;
    const double d = state_difference(rows.last().x, ref);
    std::printf("%-18s |x - x_ref| = %.3g (%zu steps)\n", scheme.c_str(), d, sum.steps);
    EXPECT_LT(d, scheme_info(scheme).order == 1 ? 0.05 : 2e-4) << scheme;
  }
}

// rkmk4's order on the rotors loop with motors: the error at t = 2 s against a reference at
// dt = 1e-4 s for dt = 0.04, 0.02, 0.01, 0.005 s; the slopes of log error against log dt lie in
// [3.5, 4.5] (asymptotic range: the motor pole at -1/motor_tau = -20 1/s has h |lambda| <= 0.8).
TEST(RotorSchemes, Rkmk4ConvergesAtOrderFourOnTheRotorsLoopWithMotors) {
  Config c = motor_flight();
  c.sim.integrator = "rkmk4";
  c.sim.dt = 1e-4;
  const State ref = final_state(c);
  std::vector<double> err;
  const std::vector<double> dts{0.04, 0.02, 0.01, 0.005};
  for (const double dt : dts) {
    c.sim.dt = dt;
    err.push_back(state_difference(final_state(c), ref));
  }
  for (std::size_t k = 1; k < dts.size(); ++k) {
    const double order = std::log(err[k - 1] / err[k]) / std::log(dts[k - 1] / dts[k]);
    std::printf("dt %.3g -> %.3g: error %.3g -> %.3g, order %.3f\n", dts[k - 1], dts[k], err[k - 1], err[k], order);
    EXPECT_GT(order, 3.5) << dts[k];
    EXPECT_LT(order, 4.5) << dts[k];
  }
}

}  // namespace
}  // namespace varp

namespace varp {
namespace {

// rotor_spin = physical with motors: the controller's hdot_z solves hdot_z = h_z(wdot(tau_z)), the
// rate of the command it produces (consistent_hdot). At states off hover (tilt, rates, lagging
// motors), the reported hdot_c and the motor ODE's h_z(wdot) must agree to round-off of the
// cancelling sum J_R sum(+-w_i) / motor_tau, not merely to the solver's iteration cap.
TEST(RotorMotors, PhysicalSpinHdotIsTheMotorsRateToRoundOff) {
  Config c = scenario_config("above-random");
  c.controller.plant = "rotors";
  c.vehicle.rotor_spin = RotorSpin::physical;
  c.vehicle.motor_tau = 0.05;
  // The loop of this configuration (rotors, motor_tau > 0), built as make_system builds it.
  const RotorLoop<VarpLaw, true> sys = make_rotor_loop<VarpLaw, true>(c, make_double_varp_law(c));
  const auto x0 = sys.initial(initial_state(c));
  double worst = 0.0;
  for (int k = 0; k < 50; ++k) {
    auto x = x0;
    x.R = so3::Exp(Vec3(0.02 * k, -0.01 * k, 0.03 * k)) * x0.R;
    x.x.segment<3>(0) += Vec3(0.01 * k, -0.02 * k, 0.015 * k);      // body rates
    x.x.tail<4>() += Vec4(2.0 * k, -1.5 * k, 1.0 * k, -0.5 * k);  // lagging motors
    RotorLoop<VarpLaw, true>::deriv_type d;
    sys(x, 0.0, d);
    ReportMemory mem;
    const StepOutputs o = sys.outputs(x, 0.0, mem);
    const Vec4 wdot = d.x.tail<4>();
    const double h_rate = std::fabs(rotor_momentum(sys.vehicle, wdot).z());
    const double scale = sys.vehicle.JR * o.w.cwiseAbs().sum() / sys.vehicle.motor_tau;
    worst = std::max(worst, std::fabs(o.hdot_torque - h_rate) / scale);
  }
  EXPECT_LT(worst, 1e-13);
}

}  // namespace
}  // namespace varp
