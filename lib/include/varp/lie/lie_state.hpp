// State of a system on SO(3) x R^N and its derivative, in the right-trivialised form that the
// Lie-group integrators use: Rdot = R [[xi]] (xi in the body frame), xdot in R^N.
#pragma once

#include <Eigen/Core>

#include "varp/lie/types.hpp"

namespace varp {

template <int N>
using VecN = Eigen::Matrix<double, N, 1>;

template <int N>
struct LieState {
  static constexpr int kDim = N;  // dimension of the Euclidean part
  Mat3 R = Mat3::Identity();      // R_WB, body to world
  VecN<N> x = VecN<N>::Zero();    // Euclidean part
};

/// Derivative in the algebra: R^T Rdot = [[xi]], xdot.
template <int N>
struct LieTangent {
  Vec3 xi = Vec3::Zero();
  VecN<N> x = VecN<N>::Zero();
};

}  // namespace varp
