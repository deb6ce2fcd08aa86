// The quadcopter's state on SO(3) x R^9: R_WB and x = [W_B (rad/s), q_W (m), v_W (m/s)] (body
// angular velocity, world position, world velocity; z up), with named views of x.
#pragma once

#include "varp/lie/lie_state.hpp"

namespace varp {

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
