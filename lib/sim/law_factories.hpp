// The built-in laws of a configuration (law_<name>.cpp registers each): the law with the
// controller's model parameters (model_vehicle) and its gains.
#pragma once

#include "varp/control/geometric_se3_law.hpp"
#include "varp/control/so3_varp_full_law.hpp"
#include "varp/control/varp_law.hpp"
#include "varp/sim/config.hpp"

namespace varp {

/// The repulsive elements of cfg (obstacles.*, attitude.*, vehicle.body_radius as the controller
/// knows it: model_vehicle): empty without obstacles and forbidden attitudes.
RepulsiveField repulsive_field(const Config& cfg);
/// double-varp: eqs. (61)-(69) with cfg's gains and tau2 frame (kv = 0).
VarpLaw make_double_varp_law(const Config& cfg);
/// double-varp-damped: the same with the velocity term gains.kv.
VarpLaw make_double_varp_damped_law(const Config& cfg);
/// so3-varp-full: eq. (36) with the error feedback gains.kappa.
So3VarpFullLaw make_so3_varp_full_law(const Config& cfg);
/// geometric-se3: Lee, Leok, McClamroch (2010) with the gains.se3_* gains.
GeometricSe3Law make_geometric_se3_law(const Config& cfg);

}  // namespace varp
