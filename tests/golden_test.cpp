// Golden regressions: the published numbers of the paper catalog, of one small optimisation and
// of one convergence study, pinned in tests/golden/ (see golden_compare.hpp for how a deliberate
// change updates them). Times and distances must agree to 1e-9 relative, statuses, flags and
// counts exactly.
#include <gtest/gtest.h>

#include <map>
#include <regex>

#include "golden_compare.hpp"
#include "run_varp.hpp"

namespace varp {
namespace {

using namespace testing_support;

class Golden : public VarpCommandTest {};

constexpr double kRelTol = 1e-9;

TEST_F(Golden, PaperCatalogSummaryMatchesTheGoldenFile) {
  const CommandResult r = run("reproduce --no-studies --no-figures --quiet --out out");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string actual = file("out/paper/summary.csv");
  const std::string golden = golden_text("paper_summary.csv", actual);
  expect_csv_matches_golden(actual, golden, kRelTol,
                            {"scenario", "figure", "status", "realizable", "targets_reached", "targets"},
                            "scenario");
}

TEST_F(Golden, SmallOptimisationHistoryMatchesTheGoldenFile) {
  const CommandResult r =
      run("optimize --scenarios horizontal,above-random --budget 16 --seed 3 --jobs 2 --quiet --out opt");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string actual = file("opt/history.csv");
  const std::string golden = golden_text("optimize_history.csv", actual);
  expect_csv_matches_golden(actual, golden, kRelTol, {"eval", "phase", "settled", "flights", "feasible"},
                            "eval");
}

/// scheme -> (order, deficient) from orders.json: each `"scheme": { ... }` object's "order" (a number
/// or null) and "deficient" (fixed-step schemes only; "" where absent).
std::map<std::string, std::pair<std::string, std::string>> orders_of(const std::string& json) {
  std::map<std::string, std::pair<std::string, std::string>> m;
  const std::regex entry(R"re("([a-z0-9-]+)": \{([^}]*)\})re");
  const std::regex order(R"re("order": ([^,\n]+))re"), deficient(R"re("deficient": (true|false))re");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), entry); it != std::sregex_iterator(); ++it) {
    const std::string body = (*it)[2];
    std::smatch o, d;
    if (!std::regex_search(body, o, order)) continue;
    m[(*it)[1]] = {o[1], std::regex_search(body, d, deficient) ? std::string(d[1]) : std::string()};
  }
  return m;
}

TEST_F(Golden, RigidBodyConvergenceOrdersMatchTheGoldenFile) {
  const CommandResult r = run(
      "converge --problem rigid-body --init.omega=1,0.5,2 --init.rotvec=0.3,-0.2,0.1 --sim.tf=2 "
      "--repeats 1 --jobs 2 --quiet --out conv");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string actual = file("conv/orders.json");
  const auto a = orders_of(actual), g = orders_of(golden_text("converge_rigid_body_orders.json", actual));
  ASSERT_GE(g.size(), 10u) << "the golden file lists every default scheme";
  ASSERT_EQ(a.size(), g.size());
  for (const auto& [scheme, og] : g) {
    ASSERT_TRUE(a.count(scheme)) << scheme;
    const auto& oa = a.at(scheme);
    EXPECT_EQ(oa.second, og.second) << scheme << ": deficient";
    double x = 0.0, y = 0.0;
    if (cell_number(og.first, y) && cell_number(oa.first, x))
      EXPECT_LE(relative_difference(x, y), kRelTol) << scheme << ": order " << oa.first << " against " << og.first;
    else
      EXPECT_EQ(oa.first, og.first) << scheme;
  }
}

}  // namespace
}  // namespace varp
