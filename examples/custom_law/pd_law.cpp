// The registry row of PdLaw: law_row instantiates its loops on every plant with every scheme, in
// this translation unit.
#include "pd_law.hpp"

#include "varp/sim/laws.hpp"
#include "varp/sim/system_model.hpp"

namespace {
PdLaw make_pd_law(const varp::Config& cfg) {
  PdLaw l;
  l.model = varp::model_vehicle(cfg.vehicle, cfg.model);
  return l;
}
}  // namespace

void register_pd_law() {
  varp::register_law(varp::law_row<PdLaw, &make_pd_law>("pd-so3", "PD law on SO(3) x R^3 (examples/custom_law)"));
}
