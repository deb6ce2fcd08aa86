// State of a system on SO(3) x R^N and its derivative, in the right-trivialised form that the
// Lie-group integrators use: Rdot = R [[xi]] (xi in the body frame), xdot in R^N.
// For the quadcopter N = 9: x = [W_B (rad/s), q_W (m), v_W (m/s)] (body angular velocity,
// world position, world velocity; z up).
#pragma once

#include <Eigen/Core>

#include "varp/so3.hpp"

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

/// The quadcopter: R_WB and x = [W_B, q_W, v_W].
using State = LieState<9>;
using StateDot = LieTangent<9>;

// Named views of the quadcopter's Euclidean part.
inline auto W(State& s) { return s.x.segment<3>(0); }  // (rad/s), body frame
inline auto q(State& s) { return s.x.segment<3>(3); }  // (m), world frame
inline auto v(State& s) { return s.x.segment<3>(6); }  // (m/s), world frame
inline Vec3 W(const State& s) { return s.x.segment<3>(0); }
inline Vec3 q(const State& s) { return s.x.segment<3>(3); }
inline Vec3 v(const State& s) { return s.x.segment<3>(6); }

}  // namespace varp
