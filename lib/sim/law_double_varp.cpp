// The laws double-varp and double-varp-damped (VarpLaw) on every plant: their registry rows, and
// with them the instantiation of every scheme for their loops.
#include "varp/sim/law_factories.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/sim/system_model.hpp"

namespace varp {

RepulsiveField repulsive_field(const Config& cfg) {
  RepulsiveField f;
  f.spheres = flight_obstacles(cfg);  // configured and random spheres, as the metrics see them
  f.body_radius_m = model_vehicle(cfg.vehicle, cfg.model).body_radius;
  f.forbidden = forbidden_attitudes(cfg.attitude.forbidden, cfg.attitude.Cr, cfg.attitude.lr);
  return f;
}

VarpLaw make_double_varp_law(const Config& cfg) {
  VarpLaw l;
  l.model = model_vehicle(cfg.vehicle, cfg.model);
  l.gains = cfg.gains;
  l.tau2_frame = cfg.controller.tau2_frame;
  l.kv = 0.0;
  l.field = repulsive_field(cfg);
  return l;
}

VarpLaw make_double_varp_damped_law(const Config& cfg) {
  VarpLaw l = make_double_varp_law(cfg);
  l.kv = cfg.gains.kv;
  return l;
}

namespace detail {
LawRow double_varp_row() {
  return law_row<VarpLaw, &make_double_varp_law>("double-varp", "the paper's law, eqs. (61)-(69)");
}
LawRow double_varp_damped_row() {
  return law_row<VarpLaw, &make_double_varp_damped_law>(
      "double-varp-damped", "the R^3-VARP steering along eps - kv v (velocity term gains.kv)");
}
}  // namespace detail

}  // namespace varp
