// Options and counters shared by every scheme, fixed-step or adaptive, ours or SUNDIALS'.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace varp {

struct IntegratorOptions {
  double dt = 0.01;       // fixed step, or initial step of an adaptive scheme (s)
  double rtol = 1e-8;     // adaptive: relative tolerance
  double atol = 1e-10;    // adaptive: absolute tolerance
  double dt_max = 0.5;    // adaptive: largest step (s)
  double dt_min = 1e-12;  // adaptive: smallest step before giving up (s)
  double psi_max = 1.0;   // exponential-coordinate charts: re-centre at |psi| = psi_max (rad)
};

struct IntegratorStats {
  std::size_t steps = 0;           // accepted steps
  std::size_t rhs_evals = 0;       // right-hand-side evaluations
  std::size_t rejected = 0;        // error-test failures (adaptive)
  std::size_t projections = 0;     // manifold projections (CVODE projection)
  std::size_t chart_switches = 0;  // chart re-centrings (exponential coordinates)
  double t_end = 0.0;
  bool stopped = false;            // the observer asked to stop
};

/// A scheme could not continue (step below dt_min, a SUNDIALS error flag, ...). The message says
/// when and why; the flight reports it as a status rather than crashing.
struct IntegratorFailure : std::runtime_error {
  double t;
  IntegratorFailure(const std::string& what, double t_fail) : std::runtime_error(what), t(t_fail) {}
};

}  // namespace varp
