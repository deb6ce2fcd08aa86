// `varp optimize` states the held-out result beside the in-sample one, on stdout and at the top
// of optimize.md, and says plainly when the best point is worse on the held-out flights (an
// overfitted search), with what to do about it; --quiet does not silence that.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "json_number.hpp"
#include "run_varp.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/studies/optimize/optimize.hpp"

namespace varp {
namespace {

using testing_support::json_number;
using testing_support::VarpCommandTest;

/// A result with in-sample objectives start -> best and held-out ones hs -> hb (within the limits:
/// ws and wb of 20).
studies::OptimizeResult held_out_result(double start, double best, double hs, double hb, std::size_t ws,
                                        std::size_t wb) {
  studies::OptimizeResult r;
  r.history.resize(2);
  r.history[0].index = 1;
  r.history[1].index = 2;
  r.history[0].e.objective = start;
  r.history[1].e.objective = best;
  r.history[0].e.c = r.history[1].e.c = {-1.0, -1.0, -1.0, 0.0};
  r.best = 1;
  r.set.flights.resize(2);
  r.set.held_out.resize(20);
  r.set.random_scenario = "horizontal";
  r.validation.start_summary.objective = hs;
  r.validation.best_summary.objective = hb;
  r.validation.start_summary.within_limits = ws;
  r.validation.best_summary.within_limits = wb;
  r.validation.start_summary.n = r.validation.best_summary.n = 20;
  return r;
}

TEST(optimize_summary, StatesTheHeldOutResultBesideTheInSampleOne) {
  const auto r = held_out_result(52.6, 51.02, 84.27, 136.5, 20, 20);
  EXPECT_EQ(studies::result_line(r), "objective 52.6 -> 51.02 in-sample (2 flights, feasible); held-out 84.27 -> "
                                     "136.5 (20 random flights of horizontal, 20 -> 20 within the limits)");
}

TEST(optimize_summary, SaysPlainlyThatAnOverfittedBestIsWorseOnHeldOutFlightsAndWhatToDo) {
  // 136.5 / 84.27 = 1.6198: 62 % worse.
  const std::string w = studies::held_out_warning(held_out_result(52.6, 51.02, 84.27, 136.5, 20, 20));
  EXPECT_EQ(w.rfind("the best point is WORSE on the held-out flights (+62 %)", 0), 0u) << w;
  EXPECT_NE(w.find("--scenarios"), std::string::npos) << w;
  EXPECT_NE(w.find("--random N"), std::string::npos) << w;
  const std::string slightly = studies::held_out_warning(held_out_result(52.6, 51.02, 100.0, 100.4, 20, 20));
  EXPECT_EQ(slightly.rfind("the best point is WORSE on the held-out flights (+0.4 %)", 0), 0u) << slightly;
  const std::string fewer = studies::held_out_warning(held_out_result(52.6, 51.02, 84.27, 80.0, 20, 17));
  EXPECT_EQ(fewer.rfind("the best point keeps fewer held-out flights within the limits (17 of 20, the start 20): ",
                        0),
            0u)
      << fewer;
  const std::string both = studies::held_out_warning(held_out_result(52.6, 51.02, 84.27, 136.5, 20, 17));
  EXPECT_EQ(both.rfind("the best point is WORSE on the held-out flights (+62 %) and keeps fewer of them within the "
                       "limits (17 of 20, the start 20): ", 0),
            0u) << both;
}

TEST(optimize_summary, SaysNothingWhenTheBestIsAlsoBetterOnHeldOutFlights) {
  EXPECT_EQ(studies::held_out_warning(held_out_result(52.6, 51.02, 84.27, 80.0, 20, 20)), "");
  auto none = held_out_result(52.6, 51.02, 0.0, 0.0, 0, 0);
  none.set.held_out.clear();
  EXPECT_EQ(studies::held_out_warning(none), "");
  EXPECT_NE(studies::result_line(none).find("no held-out flights (--validate 0)"), std::string::npos);
}

class optimize_verdict : public VarpCommandTest {};

/// The held-out part of summary.json's "validation" object.
double validation_number(const std::string& json, const std::string& key) {
  const std::size_t v = json.find("\"validation\":");
  return v == std::string::npos ? std::nan("") : json_number(json.substr(v), key);
}

/// The overfitted run of the user's report (two catalog scenarios under a narrow band): stdout and
/// the top of optimize.md carry the held-out numbers of summary.json, and the warning exactly
/// when the best point is worse there.
TEST_F(optimize_verdict, StdoutAndTheReportStateTheHeldOutVerdict) {
  const auto o = run("optimize --scenarios above,horizontal --vehicle.w_max=420 --budget 50 --jobs 2 --out o");
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string s = file("o/summary.json");
  const double hs = validation_number(s, "start_objective"), hb = validation_number(s, "best_objective");
  ASSERT_TRUE(std::isfinite(hs) && std::isfinite(hb)) << s;
  const std::string held_out =
      "held-out " + text_number(hs, 4) + " -> " + text_number(hb, 4) + " (20 random flights";
  EXPECT_NE(o.out.find(held_out), std::string::npos) << o.out;
  const std::string md = file("o/optimize.md");
  const std::string top = md.substr(0, md.find("Law "));
  EXPECT_NE(top.find(held_out), std::string::npos) << md;
  const bool worse = hb > hs;
  EXPECT_EQ(o.out.find("the best point is WORSE on the held-out flights") != std::string::npos, worse) << o.out;
  EXPECT_EQ(top.find("**Warning:** the best point is WORSE") != std::string::npos, worse) << md;
  // This run overfits: 84.89 at the start against 137.5 at the best point on the held-out flights.
  EXPECT_TRUE(worse) << o.out;
}

/// --quiet silences stdout, not the verdict: it goes to stderr as a warning.
TEST_F(optimize_verdict, AQuietRunStillWarnsOfAWorseHeldOutResultOnStderr) {
  const auto o =
      run("optimize --scenarios above,horizontal --vehicle.w_max=420 --budget 50 --jobs 2 --quiet --out o");
  ASSERT_EQ(o.code, 0) << o.err;
  EXPECT_EQ(o.out, "");
  EXPECT_NE(o.err.find("varp optimize: warning: the best point is WORSE on the held-out flights"), std::string::npos)
      << o.err;
}

}  // namespace
}  // namespace varp
