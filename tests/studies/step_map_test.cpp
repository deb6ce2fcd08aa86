// The linear step predictor (studies/stability/step_map.hpp): on x' = -a x (the attitude decaying
// alike) every fixed-step scheme of the registry linearises to its Runge-Kutta method, whose limit
// is the root of |R(-a h)| = 1 of its stability function (closed forms, and for the other tableaux
// R(z) = 1 + z b^T (I - zA)^-1 1 computed here); at the hover point of the quadcopter the
// finite-difference step Jacobian of Lie-Euler and RKMK4 is the classical stability matrix R(hA)
// of the hover Jacobian; and the two ways the search ends without a crossing say so.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "varp/integrators/registry.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/linearize.hpp"
#include "varp/sim/system.hpp"
#include "varp/studies/stability/step_map.hpp"

namespace varp {
namespace {

using namespace varp::studies;

/// x' = -a x on SO(3) x R, with the attitude decaying at the same rate (xi = -a Log R). With the
/// attitude at rest instead (xi = 0) its three directions would be neutral (eigenvalue 1 of the
/// step map at every h) and rho would never cross 1; decaying, every direction of the step map at
/// the equilibrium has the amplification R(-a h) of the scheme's Euclidean tableau (the Lie-group
/// corrections are quadratic in the distance from it).
struct LinearDecay {
  using state_type = LieState<1>;
  using deriv_type = LieTangent<1>;
  double a = 1.0;
  void operator()(const state_type& s, double, deriv_type& d) const {
    d.xi = -a * so3::Log(s.R);
    d.x = -a * s.x;
  }
};

/// R(z) = 1 + z b^T (I - z A)^-1 1 of an explicit tableau (Tab::a, Tab::b).
template <class Tab>
double stability_function(double z) {
  constexpr int s = Tab::stages;
  Eigen::MatrixXd A(s, s);
  Eigen::VectorXd b(s);
  for (int i = 0; i < s; ++i) {
    b[i] = Tab::b[i];
    for (int j = 0; j < s; ++j) A(i, j) = Tab::a[i][j];
  }
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(s, s);
  return 1.0 + z * b.dot((I - z * A).partialPivLu().solve(Eigen::VectorXd::Ones(s)));
}

/// The first x > 0 with |R(-x)| = 1: a scan in steps of 1e-3 to the first |R| >= 1, then bisection.
double real_axis_limit(const std::function<double(double)>& R) {
  double lo = 1e-3, hi = lo;
  while (std::fabs(R(-hi)) < 1.0) lo = hi, hi += 1e-3;
  for (int k = 0; k < 100; ++k) {
    const double mid = 0.5 * (lo + hi);
    (std::fabs(R(-mid)) < 1.0 ? lo : hi) = mid;
  }
  return lo;
}

/// The limit a h of each fixed scheme on the decay, from its stability function.
std::map<std::string, double> expected_limits() {
  // 1 + z + z^2/2 + z^3/6 = -1 at z = -2.5127453266183286 (x^3 - 3x^2 + 6x - 12 = 0), and the
  // RK4 polynomial at z = -2.785293563405282 (z^3 + 4 z^2 + 12 z + 24 = 0).
  const double rk3 = 2.5127453266183286, rk4 = 2.785293563405282;
  EXPECT_NEAR(rk3 * rk3 * rk3 - 3 * rk3 * rk3 + 6 * rk3 - 12, 0.0, 1e-12);
  EXPECT_NEAR(-rk4 * rk4 * rk4 + 4 * rk4 * rk4 - 12 * rk4 + 24, 0.0, 1e-12);
  return {
      {"lie-euler", 2.0},
      // Its R leaves SO(3) only through xi, which is 0 here: on x it is Euler's method.
      {"euler-embedded", 2.0},
      {"rkmk2", 2.0},
      {"rkmk4", rk4},
      {"cf4", rk4},  // its Euclidean part is the classical RK4
      {"cg3", rk3},  // a 3-stage method of order 3: R(z) is the cubic Taylor polynomial
      {"rkmk5-fixed", real_axis_limit(stability_function<Dp5Tableau>)},
      // The negative control keeps RK4's stages with equal weights: its own tableau, not RK4's.
      {"rkmk4-bad-weights", real_axis_limit(stability_function<Rk4BadWeightsTableau>)},
      {"rkmk8-fixed", real_axis_limit(stability_function<Dop8Tableau>)},
  };
}

/// The predictor's limit for Stepper on the decay with rate a, searched to a relative 1e-10.
template <class Stepper>
StepPrediction decay_prediction(double a) {
  LinearDecay sys{a};
  LinearDecay::state_type eq;
  eq.x.setZero();
  StepSearch s;
  s.dt0 = 0.01 / std::fabs(a);
  s.cap = 100.0 / std::fabs(a);
  s.rel = 1e-10;
  const LocalStep phi = local_step<Stepper>(sys, eq);
  return predict_max_dt(s, [&](double h) { return spectral_radius(step_jacobian(phi, 4, h)); });
}

TEST(step_predictor, EveryFixedSchemeOnALinearDecayCrossesAtItsStabilityFunctionsRoot) {
  const double a = 4.0;
  const std::map<std::string, double> expected = expected_limits();
  int checked = 0;
  [&]<class... S>(SchemeList<S...>) {
    const auto one = [&]<class St>() {
      if constexpr (detail::kind_of<St>() == SchemeKind::fixed) {
        ASSERT_TRUE(expected.count(St::name)) << St::name << " has no expected limit";
        const StepPrediction p = decay_prediction<St>(a);
        ASSERT_TRUE(p.max_dt()) << St::name << ": " << p.note;
        const double limit = expected.at(St::name) / a;
        EXPECT_NEAR(*p.max_dt() / limit, 1.0, 1e-6) << St::name;
        EXPECT_LT(*p.rho_stable, 1.0) << St::name;
        ++checked;
      }
    };
    (one.template operator()<S>(), ...);
  }(Schemes{});
  EXPECT_EQ(checked, static_cast<int>(expected.size()));
}

TEST(step_predictor, AnUnstableLinearisationHasNoPredictedStepAndSaysWhy) {
  const StepPrediction p = decay_prediction<LieEuler>(-1.0);  // x' = +x: rho = 1 + h
  EXPECT_FALSE(p.max_dt());
  EXPECT_FALSE(p.stable);
  EXPECT_NE(p.note.find("spectral radius >= 1"), std::string::npos) << p.note;
  EXPECT_NE(p.note.find("unstable"), std::string::npos) << p.note;
}

TEST(step_predictor, ARadiusBelowOneUpToTheCapHasNoPredictedStepAndSaysWhy) {
  StepSearch s;
  s.dt0 = 0.01;
  s.cap = 0.5;
  const StepPrediction p = predict_max_dt(s, [](double) { return 0.5; });
  EXPECT_FALSE(p.max_dt());
  EXPECT_EQ(*p.stable, 0.5);
  EXPECT_EQ(p.note, "spectral radius < 1 up to the cap 0.5 s: no linear limit in that range");
}

TEST(step_predictor, ANonFiniteStepMapHasAnInfiniteRadius) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(2, 2);
  M(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(spectral_radius(M), std::numeric_limits<double>::infinity());
  M(0, 1) = 0.0;
  M(1, 1) = -3.0;
  EXPECT_EQ(spectral_radius(M), 3.0);
}

/// sum_{k <= order} (hA)^k / k!: the stability matrix of a classical explicit RK method of that
/// order with as many stages (Euler, RK4).
Eigen::MatrixXd taylor_stability_matrix(const Eigen::MatrixXd& A, double h, int order) {
  Eigen::MatrixXd term = Eigen::MatrixXd::Identity(A.rows(), A.cols()), sum = term;
  for (int k = 1; k <= order; ++k) sum += term = term * (h * A) / k;
  return sum;
}

TEST(step_predictor, TheHoverStepJacobianOfLieEulerAndRkmk4IsTheClassicalStabilityMatrix) {
  Config cfg;
  apply_scenario(cfg, "horizontal");
  const Config c = hover_config(cfg);
  const std::unique_ptr<System> sys = make_system(c);
  const DynamicState eq = sys->hover_state(c.target.q);
  const int n = 3 + sys->dim();
  const Eigen::MatrixXd A = sys->jacobian(eq, 0.0, kJacobianStep);
  for (const auto& [scheme, order] : {std::pair<std::string, int>{"lie-euler", 1}, {"rkmk4", 4}}) {
    for (const double h : {0.01, 0.05}) {
      const Eigen::MatrixXd M = step_jacobian(system_step(*sys, scheme, eq), n, h);
      const Eigen::MatrixXd R = taylor_stability_matrix(A, h, order);
      EXPECT_LE((M - R).norm(), 1e-8 * R.norm()) << scheme << " h = " << h;
    }
  }
}

}  // namespace
}  // namespace varp
