// The law so3-varp-full (eq. 36 with its reference system) on every plant: its registry row.
#include "varp/sim/law_factories.hpp"
#include "varp/sim/system_model.hpp"

namespace varp {

So3VarpFullLaw make_so3_varp_full_law(const Config& cfg) {
  So3VarpFullLaw l;
  l.model = model_vehicle(cfg.vehicle, cfg.model);
  l.gains = cfg.gains;
  l.tau2_frame = cfg.controller.tau2_frame;
  l.kappa = cfg.gains.kappa;
  l.field = repulsive_field(cfg);
  return l;
}

namespace detail {
LawRow so3_varp_full_row() {
  return law_row<So3VarpFullLaw, &make_so3_varp_full_law>(
      "so3-varp-full", "eq. (36): a reference system with attitude error feedback gains.kappa");
}
}  // namespace detail

}  // namespace varp
