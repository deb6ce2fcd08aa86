// The wording and the numbers of varp's outputs: counts with their noun in the right number, and
// times of a fixed step written as the decimals they stand for.
#include <gtest/gtest.h>

#include <cmath>

#include "varp/sim/number_text.hpp"
#include "varp/sim/text.hpp"

namespace varp {
namespace {

TEST(TextCount, OneTakesTheSingularAndEveryOtherCountThePlural) {
  EXPECT_EQ(text::count(1, "flight"), "1 flight");
  EXPECT_EQ(text::count(0, "flight"), "0 flights");
  EXPECT_EQ(text::count(2, "flight"), "2 flights");
  EXPECT_EQ(text::count(1, "success", "successes"), "1 success");
  EXPECT_EQ(text::count(3, "success", "successes"), "3 successes");
}

TEST(OnStepGrid, AMultipleOfAStepOneOverKIsTheDecimalItStandsFor) {
  EXPECT_EQ(5262 * 0.01, 52.620000000000005);  // the product's rounding, which a summary would print
  EXPECT_EQ(on_step_grid(5262 * 0.01, 0.01), 52.62);
  EXPECT_EQ(format_number(on_step_grid(5262 * 0.01, 0.01)), "52.62");
  for (const double k : {100.0, 200.0, 1000.0, 25.0, 8.0}) {
    const double dt = 1.0 / k;
    for (int n = 0; n <= 20000; ++n) {
      const double t = n * dt, snapped = on_step_grid(t, dt);
      ASSERT_EQ(snapped, n / k) << n << " steps of " << dt;  // the correctly rounded decimal
      ASSERT_LE(std::fabs(snapped - t), 2 * std::nextafter(t, INFINITY) - 2 * t + 1e-300) << n;  // an ulp or two
    }
  }
}

TEST(OnStepGrid, LeavesEveryOtherTimeUnchanged) {
  EXPECT_EQ(on_step_grid(0.09, 0.03), 0.09);              // 0.03 is not 1/k
  EXPECT_EQ(on_step_grid(3 * 0.03, 0.03), 3 * 0.03);
  EXPECT_EQ(on_step_grid(1.2345678901234, 0.01), 1.2345678901234);  // an adaptive scheme's instant
  EXPECT_EQ(on_step_grid(52.625, 0.01), 52.625);           // half a step off the grid
  EXPECT_TRUE(std::isnan(on_step_grid(NAN, 0.01)));
  EXPECT_EQ(on_step_grid(52.620000000000005, 0.0), 52.620000000000005);
}

}  // namespace
}  // namespace varp
