// The local sensitivities of `varp optimize` (varp/studies/optimize/sensitivity.hpp): central
// differences are exact on quadratics up to round-off, so the gradient, the Hessian and its
// eigen-decomposition are checked against closed forms (a flat direction, a rotated Hessian, a
// linear function, unequal steps); then the objective's sensitivities at a point: the centre probe
// is the search's own evaluation, a parameter the law ignores is an exactly flat direction, and the
// numbers do not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "varp/sim/parameters.hpp"
#include "varp/studies/optimize/optimize.hpp"
#include "varp/studies/optimize/sensitivity.hpp"

namespace varp {
namespace {

using namespace studies;
using Eigen::MatrixXd;
using Eigen::VectorXd;

/// f(x) = c + b.x + x' A x / 2: gradient b + A x, Hessian A.
struct Quadratic {
  double c;
  VectorXd b;
  MatrixXd A;
  double operator()(const VectorXd& x) const { return c + b.dot(x) + 0.5 * x.dot(A * x); }
};

/// A rotation of R^3: about z by 0.4 rad, then about x by 1.1 rad.
MatrixXd rotation() {
  return (Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

TEST(optimize_sensitivity, ProbesAreTheCentreThenEachAxisThenEachPairTwoNSquaredPlusOne) {
  EXPECT_EQ(sensitivity_evaluations(4), 33u);
  EXPECT_EQ(sensitivity_evaluations(6), 73u);
  const VectorXd x0 = VectorXd::LinSpaced(3, 1.0, 3.0), h = VectorXd::LinSpaced(3, 0.1, 0.3);
  const std::vector<VectorXd> p = sensitivity_probes(x0, h);
  ASSERT_EQ(p.size(), sensitivity_evaluations(3));
  EXPECT_EQ(p[0], x0);
  // Each probe moves one or two coordinates by exactly their step.
  for (std::size_t k = 1; k < p.size(); ++k) {
    const VectorXd d = ((p[k] - x0).array().abs() / h.array()).matrix();
    EXPECT_NEAR(d.sum(), k <= 6 ? 1.0 : 2.0, 1e-12) << k;
  }
  EXPECT_EQ(p[1](0), x0(0) + h(0));
  EXPECT_EQ(p[2](0), x0(0) - h(0));
}

TEST(optimize_sensitivity, GradientOfALinearFunctionIsItsCoefficientsAndItsHessianZero) {
  const VectorXd a = (VectorXd(3) << 2.0, -0.5, 0.25).finished();
  const auto f = [&](const VectorXd& x) { return 4.0 + a.dot(x); };
  const VectorXd x0 = (VectorXd(3) << 0.3, -1.2, 2.0).finished();
  const Sensitivities s = local_sensitivities(f, x0, VectorXd::Constant(3, 1e-2));
  EXPECT_DOUBLE_EQ(s.f0, f(x0));
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(s.gradient(j), a(j), 1e-11);
    EXPECT_NEAR(s.gradient_rel(j), a(j) / s.f0, 1e-11);
    EXPECT_NEAR(s.forward_rel(j), s.backward_rel(j), 1e-11);  // no curvature between the two
  }
  EXPECT_LT(s.hessian.cwiseAbs().maxCoeff(), 1e-8);
}

TEST(optimize_sensitivity, QuadraticWithUnequalStepsGivesItsGradientAndHessianExactly) {
  // Unequal steps: an off-diagonal entry divided by h_j^2 instead of h_j h_k would be off by 3.
  const MatrixXd A = (MatrixXd(3, 3) << 4.0, 1.5, -0.5, 1.5, 2.0, 0.75, -0.5, 0.75, 1.0).finished();
  const Quadratic q{10.0, (VectorXd(3) << 1.0, -2.0, 0.5).finished(), A};
  const VectorXd x0 = (VectorXd(3) << 0.2, 0.1, -0.3).finished();
  const VectorXd h = (VectorXd(3) << 1e-2, 3e-2, 5e-3).finished();
  const Sensitivities s = local_sensitivities(q, x0, h);
  const VectorXd g = q.b + A * x0;
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(s.gradient(j), g(j), 1e-10) << j;
    // The one-sided slopes differ by h_j H_jj and average to the gradient.
    EXPECT_NEAR((s.forward_rel(j) - s.backward_rel(j)) * s.f0, h(j) * A(j, j), 1e-10) << j;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.hessian(j, k), A(j, k), 1e-6) << j << "," << k;
  }
  EXPECT_NEAR((s.hessian_rel * s.f0 - A).cwiseAbs().maxCoeff(), 0.0, 1e-6);
}

TEST(optimize_sensitivity, FlatDirectionOfARotatedHessianIsItsZeroEigenvalueAndItsAxis) {
  // A = Q diag(0, 1, 4) Q': flat along Q's first column, curvatures 1 and 4 along the others.
  const MatrixXd Q = rotation();
  const VectorXd lambda = (VectorXd(3) << 0.0, 1.0, 4.0).finished();
  const MatrixXd A = Q * lambda.asDiagonal() * Q.transpose();
  const Quadratic q{2.0, (VectorXd(3) << 0.3, 0.0, -0.1).finished(), A};
  const Sensitivities s = local_sensitivities(q, VectorXd::Zero(3), VectorXd::Constant(3, 1e-2));
  ASSERT_DOUBLE_EQ(s.f0, 2.0);
  // The eigenvalues of H / f0, ascending.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.eigenvalues(i), lambda(i) / 2.0, 1e-6) << i;
  for (int i = 0; i < 3; ++i) {
    const VectorXd v = s.eigenvectors.col(i);
    EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    EXPECT_NEAR(std::fabs(v.dot(Q.col(i))), 1.0, 1e-6) << i;  // the axis, up to its sign
    Eigen::Index big = 0;
    v.cwiseAbs().maxCoeff(&big);
    EXPECT_GT(v(big), 0.0) << i;  // the sign convention: the largest weight positive
  }
}

TEST(optimize_sensitivity, NormalisedSensitivitiesOfAPowerLawAreItsExponents) {
  // f = p1^a1 p2^a2 in z = ln p is exp(a.z): d ln f / d ln p = a, and H / f = a a'. Not a
  // quadratic: central differences are off by O(h^2), (a h)^2 / 6 relative for the gradient.
  const VectorXd a = (VectorXd(2) << 0.5, -2.0).finished();
  const auto f = [&](const VectorXd& z) { return std::exp(a.dot(z)); };
  const double h = 1e-2;
  const Sensitivities s = local_sensitivities(f, (VectorXd(2) << std::log(3.0), std::log(0.2)).finished(),
                                              VectorXd::Constant(2, h));
  for (int j = 0; j < 2; ++j)
    EXPECT_NEAR(s.gradient_rel(j), a(j), std::fabs(a(j)) * (a(j) * h) * (a(j) * h) / 5.0);
  EXPECT_NEAR((s.hessian_rel - a * a.transpose()).cwiseAbs().maxCoeff(), 0.0, 1e-3);
}

TEST(optimize_sensitivity, OneSidedSlopesOfAKinkHaveOppositeSignsAtAnyStep) {
  const auto f = [](const VectorXd& x) { return 1.0 + std::fabs(x(0)); };
  for (const double h : {1e-1, 1e-3}) {
    const Sensitivities s = local_sensitivities(f, VectorXd::Zero(1), VectorXd::Constant(1, h));
    EXPECT_NEAR(s.forward_rel(0), 1.0, 1e-11);
    EXPECT_NEAR(s.backward_rel(0), -1.0, 1e-11);
    EXPECT_NEAR(s.hessian_rel(0, 0), 2.0 / h, 1e-9 / h);  // grows as 1/h: no curvature
  }
}

TEST(optimize_sensitivity, RefusesMismatchedStepsValuesAndAZeroCentre) {
  const VectorXd x0 = VectorXd::Zero(2);
  EXPECT_THROW(sensitivity_probes(x0, VectorXd::Constant(3, 1e-2)), std::invalid_argument);
  EXPECT_THROW(sensitivity_probes(x0, (VectorXd(2) << 1e-2, 0.0).finished()), std::invalid_argument);
  EXPECT_THROW(sensitivities_from(VectorXd::Constant(2, 1e-2), std::vector<double>(8, 1.0)),
               std::invalid_argument);
  std::vector<double> values(9, 1.0);
  values[0] = 0.0;
  EXPECT_THROW(sensitivities_from(VectorXd::Constant(2, 1e-2), values), std::invalid_argument);
  values[0] = 1.0;
  values[5] = std::nan("");
  EXPECT_THROW(sensitivities_from(VectorXd::Constant(2, 1e-2), values), std::invalid_argument);
}

// ---------------------------------------------------------------- the objective of varp optimize

/// Two short flights (horizontal, above), searched over C1 and kv (which double-varp ignores: only
/// double-varp-damped reads it).
struct ObjectiveAtAPoint {
  Config base;
  std::vector<Variable> vars;
  ScenarioSet set;
  ObjectiveSpec spec;
  ObjectiveAtAPoint() {
    base.sim.tf = 6.0;
    ScenarioSetOptions so;
    so.scenarios = {"horizontal", "above"};
    so.validate = 0;
    so.overrides = [](Config& c) { c.sim.tf = 6.0; };
    vars = make_variables({{"gains.C1", std::nullopt}, {"gains.kv", std::nullopt}}, base, {});
    set = make_scenario_set(so, 1, vars);
  }
  ObjectiveSensitivities at(int jobs, double step = kSensitivityStep) const {
    engine::Context ctx(jobs);
    return objective_sensitivities(ctx, set.flights, vars, spec, base.vehicle.w_min, start_point(vars), step);
  }
};

TEST(optimize_sensitivity, ObjectiveCentreIsTheSearchsEvaluationAndAnIgnoredGainIsExactlyFlat) {
  const ObjectiveAtAPoint p;
  ASSERT_EQ(p.base.controller.law, "double-varp");
  const ObjectiveSensitivities z = p.at(2);
  ASSERT_TRUE(z.computed) << z.reason;
  engine::Context ctx(1);
  SetEvaluator ev(ctx, p.set.flights, p.vars, p.spec, p.base.vehicle.w_min);
  EXPECT_EQ(z.s.f0, ev.evaluate(start_point(p.vars), std::nullopt).objective);  // common random numbers
  EXPECT_EQ(z.s.evaluations, 9u);
  EXPECT_EQ(z.outside_box, 0u);
  // kv (index 1) changes nothing: its gradient, its row of H and one eigenvalue are exactly 0, and
  // that eigenvalue's eigenvector is kv's axis.
  EXPECT_EQ(z.s.gradient_rel(1), 0.0);
  EXPECT_EQ(z.s.hessian_rel(1, 1), 0.0);
  EXPECT_EQ(z.s.hessian_rel(0, 1), 0.0);
  EXPECT_NE(z.s.gradient_rel(0), 0.0);  // C1 matters
  const Eigen::Index flat = std::fabs(z.s.eigenvalues(0)) < std::fabs(z.s.eigenvalues(1)) ? 0 : 1;
  EXPECT_EQ(z.s.eigenvalues(flat), 0.0);
  EXPECT_EQ(std::fabs(z.s.eigenvectors(1, flat)), 1.0);
}

TEST(optimize_sensitivity, ALinearVariableIsProbedInUnitsOfItsRange) {
  // dJ/dz is dJ/dp times p for z = ln p and times (hi - lo) for z = p / (hi - lo): at C1 = 4 in
  // [1, 9], the linear gradient is twice the log one (up to the differences' errors: the smooth
  // itae measure keeps them small).
  ObjectiveAtAPoint p;
  p.spec.measure = TimeMeasure::itae;
  ASSERT_EQ(p.base.gains.C1, 4.0);
  p.vars = make_variables({{"gains.C1", std::make_pair(1.0, 9.0)}}, p.base, {});
  const double g_log = p.at(1).s.gradient_rel(0);
  p.vars = make_variables({{"gains.C1", std::make_pair(1.0, 9.0)}}, p.base, {"gains.C1"});
  const double g_linear = p.at(1).s.gradient_rel(0);
  EXPECT_NEAR(g_linear / g_log, 2.0, 0.1) << g_log << " " << g_linear;
}

TEST(optimize_sensitivity, ObjectiveSensitivitiesAreTheSameNumbersForAnyThreadCount) {
  const ObjectiveAtAPoint p;
  const ObjectiveSensitivities one = p.at(1), two = p.at(2);
  ASSERT_TRUE(one.computed && two.computed);
  EXPECT_EQ(one.s.gradient_rel, two.s.gradient_rel);
  EXPECT_EQ(one.s.hessian_rel, two.s.hessian_rel);
  EXPECT_EQ(one.s.eigenvectors, two.s.eigenvectors);
}

TEST(optimize_sensitivity, ProbesMayLeaveTheBoxButNotTheValidValuesOfAParameter) {
  ObjectiveAtAPoint p;
  // C1 at its upper bound: the probe above it is flown.
  p.base.gains.C1 = 40.0;
  p.vars = make_variables({{"gains.C1", std::nullopt}}, p.base, {});
  const ObjectiveSensitivities up = p.at(1);
  ASSERT_TRUE(up.computed) << up.reason;
  EXPECT_EQ(up.outside_box, 1u);
  // kv = 0 on a linear scale [0, 20]: the probe below it (kv < 0) is not a valid kv.
  p.base.gains.kv = 0.0;
  p.vars = make_variables({{"gains.kv", std::make_pair(0.0, 20.0)}}, p.base, {});
  ASSERT_FALSE(p.vars[0].log);
  const ObjectiveSensitivities below = p.at(1);
  EXPECT_FALSE(below.computed);
  EXPECT_NE(below.reason.find("gains.kv"), std::string::npos) << below.reason;
}

TEST(optimize_sensitivity, AutoComputesThemWhenTheyCostAtMostTheBudget) {
  SensitivityOptions o;
  EXPECT_EQ(sensitivities_skipped(o, 2, 9), "");
  EXPECT_NE(sensitivities_skipped(o, 2, 8).find("--budget 8"), std::string::npos);
  o.mode = SensitivityMode::on;
  EXPECT_EQ(sensitivities_skipped(o, 6, 1), "");
  o.mode = SensitivityMode::off;
  EXPECT_NE(sensitivities_skipped(o, 1, 1000).find("--sensitivities off"), std::string::npos);
  EXPECT_THROW(parse_sensitivity_mode("yes"), ConfigError);
  o.step = 0.0;
  EXPECT_THROW(check_sensitivity_options(o), ConfigError);
}

TEST(optimize_sensitivity, RunOptimizeLeavesTheProbesOutOfTheHistory) {
  OptimizeOptions o;
  o.params = parse_variable_requests("gains.C1,gains.mu", Config{}, {});
  o.set.scenarios = {"horizontal"};
  o.set.validate = 0;
  o.set.overrides = [](Config& c) { c.sim.tf = 6.0; };
  o.search.algorithm = "LN_COBYLA";
  o.search.budget = 9;  // 2 n^2 + 1: auto computes them
  engine::Context ctx(2);
  const OptimizeResult on = run_optimize(o, Config{}, ctx);
  o.sensitivity.mode = SensitivityMode::off;
  const OptimizeResult off = run_optimize(o, Config{}, ctx);
  ASSERT_TRUE(on.sensitivities.computed) << on.sensitivities.reason;
  EXPECT_FALSE(off.sensitivities.computed);
  ASSERT_EQ(on.history.size(), off.history.size());
  for (std::size_t i = 0; i < on.history.size(); ++i)
    EXPECT_EQ(on.history[i].e.objective, off.history[i].e.objective);
  EXPECT_EQ(on.sensitivities.s.f0, on.best_evaluation().objective);
}

}  // namespace
}  // namespace varp
