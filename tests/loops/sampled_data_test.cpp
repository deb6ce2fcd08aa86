// The sampled-data controller (controller.rate, controller.delay; command_sampler.hpp) and the
// sensor noise (sensor.*; sensor_noise.hpp):
//  - the hold's timing: the command that acts at t is the one sampled at the last k T <= t - delay
//    (the first sample before that), for delays on and off the sampling grid;
//  - an explicit Euler step holds its evaluation, so on the ideal plant with lie-euler a rate of
//    1 / sim.dt gives the continuous flight to round-off (and 1 / (2 sim.dt) does not); on the
//    rotors plant, where the held speeds go through the same code, bit for bit;
//  - in a flight, the torque recorded at t is the one the law computes at the state of the last
//    sample before t - delay (System::hold);
//  - the System methods of the sampled-data linearisation: at any state the plant under the
//    command that state computes is the continuous closed loop;
//  - the noise has the configured spread, depends only on the seed, and moves a flight.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "varp/lie/so3.hpp"
#include "varp/loops/command_sampler.hpp"
#include "varp/loops/sensor_noise.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/system.hpp"

namespace varp {
namespace sampled_data {  // (a unity build joins the test files: own names)
namespace {

// ---------------------------------------------------------------------------------------------
// The hold's timing
// ---------------------------------------------------------------------------------------------

/// Drive a sampler through its events up to tf, as an integrator would (stepping onto each), the
/// command of sample k being k; returns the held command right after each event time.
std::map<double, int> held_over_time(double rate, double delay, double tf) {
  CommandSampler<int> s(rate, delay);
  s.prime(0.0, 0);
  std::map<double, int> held{{0.0, s.held()}};
  for (double t = s.next_event(0.0); t <= tf; t = s.next_event(t)) {
    s.update(t, [&] { return static_cast<int>(std::lround(t * rate)); });
    held[t] = s.held();
  }
  return held;
}

/// The sample that acts at t: the last k with k T + delay <= t, sample 0 before the first.
int expected_sample(double t, double rate, double delay) {
  const double T = 1.0 / rate;
  int k = 0;
  while (static_cast<double>(k + 1) * T + delay <= t * (1 + 1e-12)) ++k;
  return k;
}

TEST(CommandSampler, TheCommandActingAtTIsTheOneSampledAtTheLastInstantBeforeTMinusTheDelay) {
  for (const double delay : {0.0, 0.1, 0.25, 0.37}) {  // on the grid (T = 0.1 s) and off it
    const auto held = held_over_time(10.0, delay, 3.0);
    for (const auto& [t, k] : held) EXPECT_EQ(k, expected_sample(t, 10.0, delay)) << "delay " << delay << ", t " << t;
    // Every sampling instant is an event, exactly; every application instant too, to round-off
    // (one on a sampling instant is that instant).
    const auto is_event = [&](double t) {
      const auto it = held.lower_bound(t - 1e-12);
      return it != held.end() && std::fabs(it->first - t) <= 1e-12;
    };
    for (int k = 1; k <= 29; ++k) {
      EXPECT_TRUE(held.count(k * 0.1)) << "sampling instant " << k * 0.1;
      if (k * 0.1 + delay <= 3.0) {
        EXPECT_TRUE(is_event(k * 0.1 + delay)) << "application instant " << k * 0.1 + delay;
      }
    }
    if (delay == 0.1 || delay == 0.0) {
      EXPECT_EQ(held.size(), 31u) << "delay " << delay << ": on the grid, no events but the sampling instants";
    }
  }
}

/// The message of the std::logic_error that f throws ("" if it throws none).
template <class F>
std::string logic_error_of(F&& f) {
  try {
    f();
  } catch (const std::logic_error& e) {
    return e.what();
  }
  return "";
}

// Every sampling and application instant is an event the integrator must stop on: a step that
// passes one would take the sample late (or skip it), so the sampler refuses it, and does not
// take the sample.
TEST(CommandSampler, AnUpdatePastAnInstantThrowsNamingTheInstantAndTheStep) {
  CommandSampler<int> s(10.0, 0.0);  // T = 0.1 s
  s.prime(0.0, 0);
  int samples = 0;
  const auto sample = [&] { return ++samples; };
  EXPECT_TRUE(s.update(0.1, sample));  // on the instant: taken and applied
  EXPECT_EQ(s.held(), 1);
  const std::string late = logic_error_of([&] { s.update(0.25, sample); });
  EXPECT_NE(late.find("the step from t = 0.1 s to t = 0.25 s"), std::string::npos) << late;
  EXPECT_NE(late.find("passed the sampling instant t_k = k T = 0.2 s"), std::string::npos) << late;
  EXPECT_EQ(samples, 1) << "no late sample";

  CommandSampler<int> d(2.0, 0.25);  // the sample of 0.5 s acts at 0.75 s
  d.prime(0.0, 0);
  EXPECT_FALSE(d.update(0.5, sample));
  const std::string applied = logic_error_of([&] { d.update(0.875, sample); });
  EXPECT_NE(applied.find("passed the application instant t_k + delay = 0.75 s"), std::string::npos) << applied;
  EXPECT_EQ(d.held(), 0) << "the command is not applied late";
  EXPECT_EQ(logic_error_of([&] { d.update(0.75, sample); }), "");  // on it: applied
  EXPECT_EQ(d.held(), 2);
}

TEST(CommandSampler, IsInactiveWithoutARateAndHasNoEvent) {
  const CommandSampler<int> s;
  EXPECT_FALSE(s.active());
  EXPECT_TRUE(std::isinf(s.next_event(0.0)));
}

// ---------------------------------------------------------------------------------------------
// Flights
// ---------------------------------------------------------------------------------------------

class Rows final : public TrajectorySink {
 public:
  void row(const FlightSample& s) override { rows.push_back(s); }
  std::vector<FlightSample> rows;
};

/// A flight that moves: 1.2 m off the target, tilted and turning; every step recorded.
Config moving_flight(const std::string& law, const std::string& plant) {
  Config c;
  c.controller.law = law;
  c.controller.plant = plant;
  c.init.q = Vec3(1.0, -0.5, 0.5);
  c.init.rotvec = Vec3(0.2, -0.1, 0.3);
  c.init.omega = Vec3(0.1, 0.2, -0.1);
  c.sim.integrator = "lie-euler";
  c.sim.dt = 0.01;
  c.sim.tf = 8.0;
  c.sim.record_every = 1;
  return c;
}

double state_difference(const State& a, const State& b) {
  return std::max({(q(a) - q(b)).norm(), (v(a) - v(b)).norm(), so3::angle(a.R.transpose() * b.R),
                   (W(a) - W(b)).norm()});
}

/// The largest state difference of two flights over their recorded rows (same times required).
double flight_difference(const Config& a, const Config& b) {
  Rows ra, rb;
  EXPECT_EQ(run_flight(a, &ra).status, FlightStatus::ok);
  EXPECT_EQ(run_flight(b, &rb).status, FlightStatus::ok);
  EXPECT_EQ(ra.rows.size(), rb.rows.size());
  double d = 0.0;
  for (std::size_t i = 0; i < std::min(ra.rows.size(), rb.rows.size()); ++i) {
    EXPECT_EQ(ra.rows[i].t, rb.rows[i].t) << "row " << i;
    d = std::max(d, state_difference(ra.rows[i].x, rb.rows[i].x));
  }
  return d;
}

// Lie-Euler evaluates the field once per step, at its start: the continuous flight holds the
// law's command over each step already. Sampling at 1 / dt takes the same command from the same
// state at the same instants. On the ideal plant the two differ only where the continuous loop
// uses eq. (68)'s closed form and the held one the rigid-body equations with the same f and tau
// (a few ulps per step): measured 4.6e-15 (double-varp) and 7.5e-15 (so3-varp-full) over 800
// steps, and 0 for geometric-se3, whose continuous loop takes the rigid-body branch too. The
// tolerance, 1e-12, is 800 steps of a few ulps of the O(1) state; half the rate (each command held
// over two steps) differs by 5e-2.
TEST(SampledFlight, AtTheStepRateEqualsTheContinuousLieEulerFlightToRoundOff) {
  for (const char* law : {"double-varp", "so3-varp-full", "geometric-se3"}) {
    const Config cont = moving_flight(law, "ideal");
    Config held = cont;
    held.controller.rate = 1.0 / cont.sim.dt;
    const double same = flight_difference(cont, held);
    held.controller.rate = 0.5 / cont.sim.dt;
    const double half = flight_difference(cont, held);
    std::printf("%-14s ideal: rate 1/dt - continuous %.3g, rate 1/(2 dt) - continuous %.3g\n", law, same, half);
    EXPECT_LT(same, 1e-12) << law;
    EXPECT_GT(half, 1e-4) << law << ": a rate of half the step rate must change the flight";
  }
}

// On the rotors plant the held speeds enter eq. (26) through the same expressions as the
// continuous loop's (with motors: wdot = (w_cmd - w) / motor_tau): bit for bit.
TEST(SampledFlight, AtTheStepRateOnTheRotorsPlantEqualsTheContinuousFlightBitForBit) {
  for (const double motor_tau : {0.0, 0.05}) {
    Config cont = moving_flight("double-varp", "rotors");
    cont.vehicle.motor_tau = motor_tau;
    Config held = cont;
    held.controller.rate = 1.0 / cont.sim.dt;
    EXPECT_EQ(flight_difference(cont, held), 0.0) << "motor_tau " << motor_tau;
    held.controller.rate = 0.5 / cont.sim.dt;
    EXPECT_GT(flight_difference(cont, held), 1e-4) << "motor_tau " << motor_tau;
  }
}

// The torque the monitor records at t is the held one: hold() of the state at the last sampling
// instant k T <= t - delay (a delay of 1.5 periods: the application instants fall between steps,
// and the first sample acts until the first delayed one arrives).
TEST(SampledFlight, TheRecordedTorqueIsTheLawsAtTheLastSampleBeforeTMinusTheDelay) {
  for (const char* integrator : {"lie-euler", "rkmk4", "rkmk45"}) {
    Config c = moving_flight("double-varp", "ideal");
    c.sim.integrator = integrator;
    c.sim.tf = 2.0;
    c.controller.rate = 50.0;  // T = 0.02 s = 2 dt
    c.controller.delay = 0.03;
    Rows rows;
    const std::unique_ptr<System> sys = make_system(c);
    ASSERT_EQ(sys->fly(&rows).status, FlightStatus::ok);
    // (A row's time is written as the decimal of the step grid when it is within round-off of
    // one: the rows at the sampling instants are matched to k T within 1e-12 s.)
    std::map<int, const FlightSample*> at_sample;  // k -> the row at k T
    for (const auto& r : rows.rows) {
      const double k = std::round(r.t * c.controller.rate);
      if (std::fabs(k / c.controller.rate - r.t) < 1e-12) at_sample[static_cast<int>(k)] = &r;
    }
    EXPECT_EQ(at_sample.size(), 101u) << integrator << ": every sampling instant is a step";
    int checked = 0;
    for (const auto& r : rows.rows) {
      const int k = expected_sample(r.t, c.controller.rate, c.controller.delay);
      const FlightSample& s = *at_sample.at(k);
      const DynamicState x{s.x.R, s.x.x};
      const Eigen::VectorXd u = sys->hold(x, s.t);
      ASSERT_EQ(u.size(), 4);
      EXPECT_EQ(r.tau, Vec3(u.segment<3>(1))) << integrator << ", t = " << r.t << ", sample " << k;
      EXPECT_EQ(r.thrust_cmd, u[0]) << integrator << ", t = " << r.t;
      ++checked;
    }
    EXPECT_GT(checked, 100);
  }
}

// ---------------------------------------------------------------------------------------------
// The System methods of the sampled-data linearisation
// ---------------------------------------------------------------------------------------------

// At any state, the plant under the command that state computes is the continuous closed loop:
// local_held_field(eq, delta, hold(retract(delta))) = local_field(eq, delta). Exact on the rotors
// plant (the same expressions); to round-off on the ideal plant (eq. 68's closed form against the
// rigid-body equations). At hover the held command is the hover thrust M g and no torque.
TEST(SampledSystem, ThePlantUnderTheCommandOfAStateIsTheContinuousClosedLoop) {
  for (const char* plant : {"ideal", "rotors"}) {
    for (const char* law : {"double-varp", "so3-varp-full", "geometric-se3"}) {
      Config c = moving_flight(law, plant);
      c.vehicle.motor_tau = 0.03;
      c.controller.rate = 100.0;
      const std::unique_ptr<System> sys = make_system(c);
      const int K = sys->reference_states();
      EXPECT_EQ(sys->held_dim(), 4 + K) << law;
      const DynamicState hover = sys->hover_state(c.target.q);
      const Eigen::VectorXd u0 = sys->hold(hover, 0.0);
      const Eigen::VectorXd f0 = sys->local_held_field(hover, 0.0, Eigen::VectorXd::Zero(3 + sys->dim()), u0);
      EXPECT_LT(f0.cwiseAbs().maxCoeff(), 1e-12) << plant << " " << law << ": hover is an equilibrium under hold";
      if (std::string(plant) == "ideal") {
        EXPECT_NEAR(u0[0], c.vehicle.mass * c.vehicle.g, 1e-12) << law;
        EXPECT_LT(u0.segment<3>(1).norm(), 1e-15) << law;
      }
      Eigen::VectorXd delta(3 + sys->dim());
      for (int i = 0; i < delta.size(); ++i) delta[i] = 0.05 * std::sin(1.0 + 2.3 * i);
      DynamicState s = hover;
      s.R = hover.R * so3::Exp(Vec3(delta.head<3>()));
      s.x = hover.x + delta.tail(sys->dim());
      const Eigen::VectorXd held = sys->local_held_field(hover, 0.0, delta, sys->hold(s, 0.0));
      const Eigen::VectorXd cont = sys->local_field(hover, 0.0, delta);
      const double d = (held - cont).cwiseAbs().maxCoeff();
      if (std::string(plant) == "rotors")
        EXPECT_EQ(d, 0.0) << law;
      else
        EXPECT_LT(d, 1e-12 * (1.0 + cont.cwiseAbs().maxCoeff())) << law;
      // And a different command gives a different field (the test can fail).
      Eigen::VectorXd u = sys->hold(s, 0.0);
      u[0] *= 1.01;
      EXPECT_GT((sys->local_held_field(hover, 0.0, delta, u) - cont).cwiseAbs().maxCoeff(), 1e-6) << law;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Sensor noise
// ---------------------------------------------------------------------------------------------

// Each channel's error is N(0, sigma^2) per axis: over 20000 samples the sample standard deviation
// is within 3 % of sigma (its relative standard error is 0.5 %) and the mean within 5 standard
// errors of 0. The attitude error is R^T R_seen = Exp(sigma_a n).
TEST(SensorNoise, EachChannelHasTheConfiguredStandardDeviationPerAxis) {
  const SensorSigmas sigma{0.02, 0.05, 0.01, 0.3};
  SensorNoise noise(sigma, 7);
  LieState<9> s;
  s.R = so3::Exp(Vec3(0.3, -0.2, 0.5));
  s.x << 0.1, -0.2, 0.3, 1.0, 2.0, 3.0, -0.5, 0.5, 0.25;
  const int n = 20000;
  Eigen::Matrix<double, 12, 1> sum = Eigen::Matrix<double, 12, 1>::Zero(), sq = sum;
  for (int i = 0; i < n; ++i) {
    const LieState<9> m = noise.seen(s);
    Eigen::Matrix<double, 12, 1> e;
    e << m.x.segment<3>(3) - s.x.segment<3>(3), m.x.segment<3>(6) - s.x.segment<3>(6),
        so3::Log(s.R.transpose() * m.R), m.x.segment<3>(0) - s.x.segment<3>(0);
    sum += e;
    sq += e.cwiseProduct(e);
  }
  const double sd[4] = {sigma.position, sigma.velocity, sigma.attitude, sigma.rate};
  for (int j = 0; j < 12; ++j) {
    const double mean = sum[j] / n, var = sq[j] / n - mean * mean, want = sd[j / 3];
    EXPECT_NEAR(std::sqrt(var), want, 0.03 * want) << "component " << j;
    EXPECT_LT(std::fabs(mean), 5.0 * want / std::sqrt(n)) << "component " << j;
  }
}

// The noise is drawn from sim.seed: the same seed gives the same flight bit for bit, another seed
// another flight, and noise moves a drone that starts at rest at its target.
TEST(SensorNoise, AFlightsNoiseDependsOnlyOnItsSeedAndMovesTheDrone) {
  Config c;  // at rest at its target: nothing moves it but the noise
  c.sim.tf = 3.0;
  c.controller.rate = 100.0;
  c.sensor.position_sigma = 0.01;
  c.sensor.attitude_sigma = 0.002;
  EXPECT_EQ(trivial_flight_reason(c), "") << "a noisy flight measures something";
  const Summary a = run_flight(c), b = run_flight(c);
  c.sim.seed = 2;
  const Summary other = run_flight(c);
  ASSERT_EQ(a.status, FlightStatus::ok) << a.reason;
  EXPECT_EQ(a.final_distance, b.final_distance);
  EXPECT_EQ(a.itae, b.itae);
  EXPECT_GT(a.final_distance, 0.0);
  EXPECT_NE(a.final_distance, other.final_distance);
  c.sensor = SensorOptions{};
  EXPECT_NE(trivial_flight_reason(c), "") << "without noise the flight is at rest";
}

// The held command meets the same air as the continuous law: in a mean wind with turbulence,
// sampling at the step rate still gives the continuous Lie-Euler flight (bit for bit on the rotors
// plant, to round-off on the ideal one), so the drag of the held field acts on v - v_wind too.
TEST(SampledFlight, AtTheStepRateInWindEqualsTheContinuousFlight) {
  for (const char* plant : {"ideal", "rotors"}) {
    Config cont = moving_flight("geometric-se3", plant);
    cont.wind.mean = Vec3(1.5, -0.5, 0.2);
    cont.wind.turbulence = Turbulence::moderate;
    Config held = cont;
    held.controller.rate = 1.0 / cont.sim.dt;
    const double d = flight_difference(cont, held);
    if (std::string(plant) == "rotors")
      EXPECT_EQ(d, 0.0) << plant;
    else
      EXPECT_LT(d, 1e-12) << plant;
    Config still = held;
    still.wind = WindOptions{};
    EXPECT_GT(flight_difference(held, still), 1e-3) << plant << ": the wind must move the flight";
  }
}

}  // namespace
}  // namespace sampled_data
}  // namespace varp
