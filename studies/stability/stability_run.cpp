// run_stability (stability.hpp): the selected analyses, in a fixed order.
#include "varp/studies/stability/stability.hpp"

namespace varp::studies {

StabilityResult run_stability(const StabilityOptions& o, const Config& base, engine::Context& ctx) {
  validate_stability(o, base);
  StabilityResult r;
  r.options = o;
  r.base = base;
  std::optional<DtReference> ref;
  if (o.has(StabilityAnalysis::dt)) ref = dt_reference(o, base);
  ctx.begin("stability", stability_fingerprint(o, base));
  if (o.has(StabilityAnalysis::hover)) r.hover = hover_analysis(o, base);
  if (o.has(StabilityAnalysis::drag)) r.drag = drag_analysis(o, base, ctx);
  if (ref) r.dt = max_dt_analysis(o, *ref, ctx);
  if (o.has(StabilityAnalysis::gains)) r.gains = gain_map_analysis(o, base, ctx);
  if (o.has(StabilityAnalysis::basin)) r.basin = basin_analysis(o, base, ctx);
  if (o.has(StabilityAnalysis::floor)) r.floor = floor_analysis(o, base, ctx);
  if (o.has(StabilityAnalysis::rate)) r.rate = rate_analysis(o, base, ctx);
  if (o.has(StabilityAnalysis::traps)) r.traps = traps_analysis(o, base, ctx);
  return r;
}

}  // namespace varp::studies
