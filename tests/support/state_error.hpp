// Test support: the distance between two states on SO(3) x R^N that the convergence tests fit
// orders to.
#pragma once

#include "varp/lie/lie_state.hpp"
#include "varp/lie/so3.hpp"

namespace varp::testing_support {

/// |Log(R_a^T R_b)| + |x_a - x_b|: the geodesic distance of the attitudes plus the Euclidean one
/// of the rest.
template <int N>
double state_error(const LieState<N>& a, const LieState<N>& b) {
  return so3::Log(a.R.transpose() * b.R).norm() + (a.x - b.x).norm();
}

}  // namespace varp::testing_support
