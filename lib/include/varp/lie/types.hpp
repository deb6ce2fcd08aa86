// The vector and matrix types of R^3 and SO(3), the rotor vector type of R^4, and pi: what a header needs to name a state, a
// parameter or a result without the group's operations. The operations (Exp, Log, Jacobians) are
// in so3.hpp; a header that only stores or passes vectors includes this one, because each inline
// Eigen expression costs every translation unit that includes it (build time, docs/performance.md).
#pragma once

#include <Eigen/Core>

namespace varp {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec4 = Eigen::Vector4d;  // one value per rotor

namespace so3 {
inline constexpr double kPi = 3.141592653589793238462643383279502884;
}  // namespace so3

}  // namespace varp
