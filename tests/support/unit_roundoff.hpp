// The unit round-off of double, 2^-53: the scale of the tolerances of tests that compare one
// quantity computed by two formulas (a few to a few hundred round-offs of the terms' magnitude).
#pragma once

inline constexpr double kUnitRoundoff = 0x1.0p-53;
