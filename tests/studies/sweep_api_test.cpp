// The sweep through its C++ API (studies/sweep/sweep.hpp): the point rows round trip exactly, the
// designs have their documented closed forms, plan_sweep refuses exactly the points validate would
// refuse (with validate's message), run_sweep records the responses and the success of direct
// flights, and write_sweep writes what the `varp sweep` command writes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <stdexcept>

#include "run_varp.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/sweep/sweep.hpp"

namespace varp::studies {
namespace {

namespace fs = std::filesystem;

const ParamSpec* param(const std::string& name) { return find_param(name); }

/// A 4 m flight, short: every response is non-trivial, fast to run.
Config short_horizontal(double tf = 6.0) {
  Config c;
  apply_scenario(c, "horizontal");
  c.sim.tf = tf;
  return c;
}

SweepOptions grid_options(const std::string& bounds, const std::string& partitions) {
  SweepOptions o;
  o.method = "grid";
  o.bounds = bounds;
  o.partitions = partitions;
  return o;
}

TEST(SweepPoint, RoundTripsEveryFieldExactly) {
  SweepPoint p;
  p.index = 12;
  p.values = {0.1 + 0.2, -1.0 / 3.0, 1e-300, std::numeric_limits<double>::infinity()};
  p.status = FlightStatus::integrator_failure;
  p.responses = {std::nullopt, 2.0 / 3.0, std::nullopt, -0.0, 7e22};
  p.success = true;
  SweepPoint none;  // no values, no responses
  none.status = FlightStatus::undefined_state;
  SweepPoint one_missing = none;  // one response, not there: another row than none
  one_missing.responses = {std::nullopt};
  for (const SweepPoint& q : {p, none, one_missing}) {
    const SweepPoint back = SweepPoint::from_text(q.to_text());
    EXPECT_EQ(back, q) << q.to_text();
    EXPECT_EQ(back.to_text(), q.to_text());
    EXPECT_EQ(q.to_text().substr(0, q.csv_row().size()), q.csv_row()) << "the log row begins with it";
  }
  EXPECT_EQ(none.csv_row(), "0,undefined_state");
  EXPECT_EQ(one_missing.csv_row(), "0,undefined_state,");
  EXPECT_EQ(p.csv_row(), "12,0.30000000000000004,-0.3333333333333333,1e-300,inf,integrator_failure,,"
                         "0.6666666666666666,,-0,7e+22");
}

TEST(SweepPoint, RefusesARowThatIsNotOne) {
  for (const char* bad : {"", "0,2,ok", "0,2,ok;1", "0,2,ok;2;1", "0,2,maybe;1;0", "0,x,ok;1;0",
                          "0,2,ok,y;1;0", "0,2,ok;1;2", "a,2,ok;1;0",
                          "0,2,ok;18446744073709551615;0"})
    EXPECT_THROW(SweepPoint::from_text(bad), std::runtime_error) << bad;
}

TEST(SweepDesigns, GridIsTheFullTensorOfNPlusOneValuesPerAxisWithTheFirstFastest) {
  const SweepBounds b{{param("gains.C1"), param("gains.C2"), param("gains.mu")},
                     {2.0, 0.01, 0.3},
                     {6.0, 0.04, 2.0}};
  const std::vector<int> n{3, 1, 2};
  const SweepDesign d = grid_design(b, n);
  ASSERT_EQ(d.points.size(), 4u * 2u * 3u);
  EXPECT_EQ(d.params, b.params);
  std::set<std::vector<double>> distinct(d.points.begin(), d.points.end());
  EXPECT_EQ(distinct.size(), d.points.size());
  for (std::size_t m = 0; m < d.points.size(); ++m) {
    const std::size_t k0 = m % 4, k1 = (m / 4) % 2, k2 = m / 8;
    EXPECT_DOUBLE_EQ(d.points[m][0], 2.0 + 4.0 * static_cast<double>(k0) / 3.0) << m;
    EXPECT_EQ(d.points[m][1], k1 == 0 ? 0.01 : 0.04) << m;  // end points exact
    EXPECT_DOUBLE_EQ(d.points[m][2], 0.3 + 1.7 * static_cast<double>(k2) / 2.0) << m;
  }
  EXPECT_EQ(d.points.back(), (std::vector<double>{6.0, 0.04, 2.0}));
  EXPECT_THROW(grid_design(b, {1000, 1000, 1000}), ConfigError) << "more than 10^8 points";
}

TEST(SweepDesigns, VectorAndCenteredHaveTheirClosedForms) {
  const std::vector<const ParamSpec*> ps{param("gains.C1"), param("gains.C2")};
  const SweepDesign v = vector_design(ps, {2.0, 0.01}, {4.1, 0.03}, 7);
  ASSERT_EQ(v.points.size(), 8u);
  EXPECT_EQ(v.points.front(), (std::vector<double>{2.0, 0.01}));
  EXPECT_EQ(v.points.back(), (std::vector<double>{4.1, 0.03}));
  for (std::size_t k = 0; k < 8; ++k)
    EXPECT_NEAR(v.points[k][0], 2.0 + 2.1 * static_cast<double>(k) / 7.0, 1e-14);

  const SweepDesign c = centered_design(ps, {4.0, 0.02}, {0.5, 0.005}, 2);
  ASSERT_EQ(c.points.size(), 2u * 2u * 2u + 1u);
  EXPECT_EQ(c.points[0], (std::vector<double>{4.0, 0.02}));
  const std::vector<int> offsets{-2, -1, 1, 2};
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t j = 0; j < 4; ++j) {
      const auto& pt = c.points[1 + 4 * i + j];
      EXPECT_EQ(pt[1 - i], c.points[0][1 - i]) << "one axis moves at a time";
      EXPECT_NEAR(pt[i], c.points[0][i] + offsets[j] * (i == 0 ? 0.5 : 0.005), 1e-15);
    }
  EXPECT_THROW(centered_design(ps, {4.0, 0.02}, {0.5, 0.0}, 1), ConfigError);
}

TEST(SweepDesigns, LhsHasOneSamplePerStratumPerAxisAndDependsOnlyOnTheSeed) {
  const SweepBounds b{{param("gains.C1"), param("gains.mu")}, {2.0, 0.2}, {6.0, 2.0}};
  const std::size_t n = 40;
  const SweepDesign d = lhs_design(b, n, 7);
  ASSERT_EQ(d.points.size(), n);
  for (std::size_t i = 0; i < 2; ++i) {
    std::vector<int> per_stratum(n, 0);
    for (const auto& pt : d.points) {
      ASSERT_GE(pt[i], b.lo[i]);
      ASSERT_LE(pt[i], b.hi[i]);
      const double u = (pt[i] - b.lo[i]) / (b.hi[i] - b.lo[i]) * static_cast<double>(n);
      ++per_stratum.at(std::min<std::size_t>(static_cast<std::size_t>(u), n - 1));
    }
    EXPECT_EQ(per_stratum, std::vector<int>(n, 1)) << i;
  }
  EXPECT_EQ(lhs_design(b, n, 7).points, d.points);
  EXPECT_NE(lhs_design(b, n, 8).points, d.points);
}

TEST(SweepOptionsCheck, NamesTheMisusedOrMissingOption) {
  SweepOptions o = grid_options("C1=1:2", "2");
  EXPECT_EQ(sweep_usage_problem(o), "");
  o.steps = "3";
  EXPECT_EQ(sweep_usage_problem(o), "--steps is not used by --method grid (it is for --method vector)");
  o.steps.reset();
  o.partitions.reset();
  EXPECT_EQ(sweep_usage_problem(o), "--method grid needs --partitions");
  o.method = "list";
  o.bounds.reset();
  EXPECT_EQ(sweep_usage_problem(o), "--method list needs exactly one of --points and --points-file");
  try {
    make_sweep_design(o);
    ADD_FAILURE() << "a list without points";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "--method list needs exactly one of --points and --points-file");
  }
  o.method = "spiral";
  EXPECT_THROW(make_sweep_design(o), ConfigError);
  EXPECT_THROW(check_sweep_responses({"ok", "ok"}), ConfigError);
  EXPECT_THROW(check_sweep_responses({"nope"}), ConfigError);
}

/// validate's message for c ("" if valid).
std::string validate_message(const Config& c) {
  try {
    validate(c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return {};
}

TEST(PlanSweep, RefusesExactlyThePointsValidateRefusesWithItsMessage) {
  const Config base = short_horizontal(2.0);
  // Design order mu, C1, sim.dt: two rows failing at once are reported in table order (C1 first),
  // a step above tf by a cross check.
  const std::vector<std::string> points{"mu=0.5,C1=2,sim.dt=0.01", "mu=-1,C1=-1,sim.dt=0.01",
                                        "mu=-1,C1=2,sim.dt=0.01", "mu=0.5,C1=2,sim.dt=3"};
  std::size_t refused = 0;
  for (const std::string& pt : points) {
    SweepOptions o;
    o.method = "list";
    o.points = "mu=0.5,C1=2,sim.dt=0.01; " + pt;
    Config c = base;
    const SweepDesign d = make_sweep_design(o);
    for (std::size_t i = 0; i < d.params.size(); ++i) *d.params[i]->number(c) = d.points[1][i];
    const std::string expected = validate_message(c);
    std::string got;
    try {
      plan_sweep(o, base);
    } catch (const ConfigError& e) {
      got = e.what();
    }
    const std::string prefix = "sweep point 1 (" + sweep_point_text(d, 1) + "): ";
    EXPECT_EQ(got, expected.empty() ? "" : prefix + expected) << pt;
    refused += !expected.empty();
  }
  EXPECT_EQ(refused, 3u);
  Config both = base;
  both.gains.C1 = -1;
  both.gains.mu = -1;
  EXPECT_NE(validate_message(both).find("--gains.C1:"), std::string::npos)
      << "the case of two failing rows tells table order from design order";
}

TEST(PlanSweep, RefusesASweepWhosePointsAllMeasureNothing) {
  EXPECT_THROW(plan_sweep(grid_options("C1=1:2", "1"), Config{}), ConfigError);
  EXPECT_NO_THROW(plan_sweep(grid_options("C1=1:2", "1"), short_horizontal()));
}

TEST(PlanSweep, ChecksADesignMadeInCppLikeOneFromTheOptions) {
  const SweepOptions o = grid_options("C1=2:6", "2");
  const SweepPlan from_text = plan_sweep(o, short_horizontal());
  const SweepPlan typed =
      plan_sweep(o, grid_design({{param("gains.C1")}, {2.0}, {6.0}}, {2}), short_horizontal());
  EXPECT_EQ(typed.design.points, from_text.design.points);
  EXPECT_EQ(sweep_fingerprint(typed), sweep_fingerprint(from_text));
  const std::vector<const ParamSpec*> c1{param("gains.C1")};
  EXPECT_THROW(plan_sweep(o, SweepDesign{c1, {}}, short_horizontal()), ConfigError) << "no points";
  EXPECT_THROW(plan_sweep(o, SweepDesign{c1, {{2.0, 3.0}}}, short_horizontal()), ConfigError)
      << "2 values, 1 parameter";
  EXPECT_THROW(plan_sweep(o, SweepDesign{c1, {{-2.0}}}, short_horizontal()), ConfigError) << "gains.C1 >= 0";
}

TEST(RunSweep, RecordsTheResponsesAndSuccessOfDirectFlights) {
  // Over sim.tf: the short flights end before they settle (no success), the long ones settle.
  SweepOptions o;
  o.method = "vector";
  o.from = "sim.tf=1";
  o.to = "sim.tf=40";
  o.steps = "3";
  o.responses = {"time_to_target", "met_target", "final_distance"};
  engine::Context ctx(2);
  Config vertical;
  apply_scenario(vertical, "vertical");
  const SweepResult r = run_sweep(o, vertical, ctx);
  ASSERT_EQ(r.points.size(), 4u);
  std::size_t settled = 0;
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    const SweepPoint& p = r.points[k];
    EXPECT_EQ(p.index, k);
    const Summary s = run_flight(r.plan.point_config(k));
    EXPECT_EQ(p.status, s.status);
    EXPECT_EQ(p.responses[0], s.time_to_target);
    EXPECT_EQ(p.responses[2], s.final_distance);
    EXPECT_EQ(p.success, *p.responses[1] == 1.0) << "success is met_target";
    settled += p.responses[0].has_value();
  }
  EXPECT_EQ(r.successes, settled);
  EXPECT_GT(r.successes, 0u);
  EXPECT_LT(r.successes, r.points.size());
  EXPECT_EQ(r.missing, (std::vector<std::size_t>{r.points.size() - settled, 0, 0}));
  std::size_t total = 0;
  for (const auto& [status, n] : r.by_status) total += n;
  EXPECT_EQ(total, r.points.size());
  EXPECT_EQ(r.by_status.size(), 4u);
}

class SweepFiles : public testing_support::VarpCommandTest {};

TEST_F(SweepFiles, WriteSweepWritesWhatTheCommandWrites) {
  const SweepOptions o = grid_options("C1=2:6,mu=0.3:2", "2");
  engine::Context ctx(1);
  const SweepResult r = run_sweep(o, short_horizontal(), ctx);
  EXPECT_EQ(r.evaluated, 0u) << "without resume_in nothing is logged";
  const fs::path written = write_sweep(r, {"sweep", {"varp", "sweep"}, {}}, path("api/"));
  EXPECT_EQ(written, path("api"));
  const auto res = run("sweep --method grid --bounds 'C1=2:6,mu=0.3:2' --partitions 2 --scenario horizontal "
                       "--sim.tf=6 --quiet --out cli");
  ASSERT_EQ(res.code, 0) << res.err;
  for (const std::string f : {"sweep.csv", "summary.json", "config.ini"})
    EXPECT_EQ(file("api/" + f), file("cli/" + f)) << f;
  EXPECT_EQ(testing_support::lines(file("api/sweep.csv")).size(), 10u);
}

TEST_F(SweepFiles, AResumedRunGivesBackTheSamePoints) {
  const SweepOptions o = grid_options("C1=2:6", "5");
  const SweepPlan plan = plan_sweep(o, short_horizontal(3.0));
  engine::Context first(2);
  first.resume_in(path("out"));
  const SweepResult a = run_sweep(plan, first);  // not finished: the partial logs stay
  EXPECT_EQ(a.evaluated, 6u);
  engine::Context second(1);
  second.resume_in(path("out"));
  const SweepResult b = run_sweep(plan, second);
  EXPECT_EQ(b.resumed, 6u);
  EXPECT_EQ(b.evaluated, 0u);
  EXPECT_EQ(b.points, a.points);
  EXPECT_EQ(b.successes, a.successes);
}

}  // namespace
}  // namespace varp::studies
