// `varp converge`: the estimated orders are right on the closed-form body, a wrong scheme is
// caught, and the outputs do not depend on --jobs.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>

#include "run_varp.hpp"

namespace varp {
namespace {

using testing_support::VarpCommandTest;

/// The "order" of scheme s in orders.json (a flat two-level object written by our JsonWriter).
double order_of(const std::string& json, const std::string& scheme) {
  const std::regex re("\"" + scheme + "\": \\{[^}]*?\"order\": ([-+0-9.eE]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return std::nan("");
  return std::stod(m[1]);
}

// A lively torque-free body (|W0| ~ 2.3 rad/s) over 2 s; dts 0.04 ... 0.00125.
const char* kRigidBody =
    "converge --problem rigid-body --init.omega=1,0.5,2 --init.rotvec=0.3,-0.2,0.1 --sim.tf=2 "
    "--repeats 1 --quiet";

class converge_command : public VarpCommandTest {};

TEST_F(converge_command, OrdersOnTheClosedFormBodyAreWithinPointTwoOfNominal) {
  const auto r = run(std::string(kRigidBody) +
                     " --schemes lie-euler,euler-embedded,rkmk2,cg3,rkmk4 --out cv");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string json = file("cv/orders.json");
  const std::pair<const char*, double> nominal[] = {
      {"lie-euler", 1}, {"euler-embedded", 1}, {"rkmk2", 2}, {"cg3", 3}, {"rkmk4", 4}};
  for (const auto& [s, p] : nominal) EXPECT_NEAR(order_of(json, s), p, 0.2) << s << "\n" << json;
}

TEST_F(converge_command, AdaptiveErrorsAreProportionalToTheTolerance) {
  // With error-per-step control the global error scales like the tolerance (slope ~1): the band
  // [0.7, 1.3] allows the usual departure of a few tenths of these codes' step controllers.
  const auto r = run(std::string(kRigidBody) +
                     " --schemes rkmk45,arkode-dp5-expc --tols 1e-5,1e-6,1e-7,1e-8,1e-9,1e-10 --out cv");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string json = file("cv/orders.json");
  for (const char* s : {"rkmk45", "arkode-dp5-expc"}) {
    const double k = order_of(json, s);
    EXPECT_GT(k, 0.7) << s;
    EXPECT_LT(k, 1.3) << s;
  }
}

TEST_F(converge_command, AWrongTableauIsDetectedAsOrderDeficient) {
  // rkmk4-bad-weights: RK4 with equal weights 1/4 (consistent, order 2): a fourth-order claim must
  // not survive the same fit.
  const auto r = run(std::string(kRigidBody) + " --schemes rkmk4-bad-weights --out cv");
  ASSERT_EQ(r.code, 0) << r.err;
  const double k = order_of(file("cv/orders.json"), "rkmk4-bad-weights");
  EXPECT_LT(k, 4.0 - 0.2);
  EXPECT_NEAR(k, 2.0, 0.2);
}

TEST_F(converge_command, OutputsAreIdenticalForOneAndTwoJobs) {
  const std::string args = std::string(kRigidBody) + " --schemes lie-euler,rkmk2,rkmk45";
  ASSERT_EQ(run(args + " --jobs 1 --out a").code, 0);
  ASSERT_EQ(run(args + " --jobs 2 --out b").code, 0);
  for (const char* f : {"convergence.csv", "orders.json", "cost_to_reach.csv", "reference.json"}) {
    const std::string fa = file(std::string("a/") + f), fb = file(std::string("b/") + f);
    EXPECT_FALSE(fa.empty()) << f;
    // cost_to_reach.csv has a wall-time column: compare the deterministic columns only.
    if (std::string(f) == "cost_to_reach.csv") continue;
    EXPECT_EQ(fa, fb) << f;
  }
}

TEST_F(converge_command, ReferenceOfTheFlightIsTwoIndependentSolutionsThatAgree) {
  const auto r = run("converge --scenario horizontal-random --sim.tf=5 --schemes rkmk4 --dts 0.02,0.01 "
                     "--repeats 1 --quiet --out cv");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string ref = file("cv/reference.json");
  EXPECT_NE(ref.find("arkode-v8-expc"), std::string::npos);
  EXPECT_NE(ref.find("rkmk4 dt="), std::string::npos);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(ref, m, std::regex("\"reference_difference\": ([-+0-9.eE]+)")));
  EXPECT_LT(std::stod(m[1]), 1e-9);  // both are far more accurate than the runs they judge
}

TEST_F(converge_command, RejectsUnknownSchemeAndBadSteps) {
  auto r = run("converge --problem rigid-body --init.omega=1,0,0 --schemes foo --out cv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--schemes"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("cv")));
  r = run("converge --problem rigid-body --init.omega=1,0,0 --dts 0.01,-1 --out cv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--dts"), std::string::npos) << r.err;
  r = run("converge --problem nonsense --out cv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--problem"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(path("cv")));
}

}  // namespace
}  // namespace varp
