// The law geometric-se3 (Lee, Leok, McClamroch 2010) on every plant: its registry row.
#include "varp/sim/law_factories.hpp"
#include "varp/sim/system_model.hpp"

namespace varp {

GeometricSe3Law make_geometric_se3_law(const Config& cfg) {
  GeometricSe3Law l;
  l.model = model_vehicle(cfg.vehicle, cfg.model);
  l.gains = cfg.se3;
  return l;
}

namespace detail {
LawRow geometric_se3_row() {
  return law_row<GeometricSe3Law, &make_geometric_se3_law>(
      "geometric-se3", "Lee, Leok, McClamroch (2010) on SE(3), gains.se3_*");
}
}  // namespace detail

}  // namespace varp
