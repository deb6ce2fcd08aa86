// Wall-clock seconds for a study's timing fields and budgets (steady clock: never goes back).
#pragma once

#include <chrono>

namespace varp::studies {

/// Seconds elapsed since t0.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace varp::studies
