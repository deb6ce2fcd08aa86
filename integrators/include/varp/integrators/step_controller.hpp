// Step-size control of the adaptive drivers, a piece of its own (as odeint's controlled steppers):
// the PI controller of DOPRI5 (Hairer-Norsett-Wanner I, Sec. II.4, after Gustafsson):
//   accepted: h_new = h * clamp(0.9 err^-(1/(q+1) - 0.75 beta) err_prev^beta, 0.2, 5), beta = 0.04,
//             err_prev the error of the last accepted step (floored at 1e-4), no growth right
//             after a rejection, and h_new <= dt_max;
//   rejected: h_new = h * clamp(0.9 err^-1/(q+1), 0.2, 1), a non-finite error (a stage left the
//             domain of the field) with the factor 0.2;
// q the order of the embedded error estimate (4 for Dormand-Prince 5(4)).
#pragma once

#include <algorithm>
#include <cmath>

namespace varp {

class PiStepController {
 public:
  static constexpr double kSafety = 0.9, kFacMin = 0.2, kFacMax = 5.0, kBeta = 0.04;
  static constexpr double kErrFloor = 1e-4;  // err_prev after a reset and its lower bound

  PiStepController(int error_order, double dt_max)
      : order_(error_order), expo_(1.0 / (error_order + 1) - 0.75 * kBeta), dt_max_(dt_max) {}

  /// The next step after an accepted step of size hs with scaled error err <= 1. h is the step the
  /// controller had proposed; `clipped`: hs was cut to land on an event or tf (which says nothing
  /// against h).
  double accepted(double hs, double h, double err, bool clipped) {
    double fac = err > 0.0 ? kSafety * std::pow(err, -expo_) * std::pow(err_prev_, kBeta) : kFacMax;
    fac = std::clamp(fac, kFacMin, last_rejected_ ? 1.0 : kFacMax);
    double h_new = hs * fac;
    if (clipped) h_new = std::max(h_new, h);
    err_prev_ = std::max(err, kErrFloor);
    last_rejected_ = false;
    return std::min(h_new, dt_max_);
  }

  /// The step to retry after a rejected step of size hs with scaled error err (> 1 or not finite).
  double rejected(double hs, double err) {
    const double fac = std::isfinite(err)
                           ? std::clamp(kSafety * std::pow(err, -1.0 / (order_ + 1)), kFacMin, 1.0)
                           : kFacMin;
    last_rejected_ = true;
    return hs * fac;
  }

  /// Forget the error history (after an event or a change of the vector field).
  void reset_history() { err_prev_ = kErrFloor; }

 private:
  int order_;
  double expo_, dt_max_;
  double err_prev_ = kErrFloor;
  bool last_rejected_ = false;
};

}  // namespace varp
