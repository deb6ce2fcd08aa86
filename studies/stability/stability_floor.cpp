// The floor analysis of the stability study (stability.hpp, settling_floor.hpp): the paper's law
// over two gain planes, the closed-form hover abscissa of each channel with the base flight flown
// at every point, and the best slowest mode over the whole search box.
#include <cmath>

#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/stability/stability.hpp"

namespace varp::studies {

namespace {

/// The paper's law with base's plant, frame and scenario.
Config paper_law(const Config& base) {
  Config c = base;
  c.controller.law = "double-varp";
  return c;
}

std::vector<double> plane_axis(const std::string& param, int n) {
  const auto [lo, hi] = *find_param(param)->search_bounds;
  return SweepRange{lo, hi, n, true}.values();
}

std::optional<double> linear_estimate(const Vec3& rate, const Vec3& delta, double tol) {
  if (!(rate.maxCoeff() < 0.0)) return std::nullopt;
  return channel_settling_floor_s(delta, rate, tol);
}

/// Item i: plane i / n^2, then x, then y.
FloorRow floor_row(const StabilityOptions& o, const Config& base, std::size_t i) {
  const std::size_t n = static_cast<std::size_t>(o.floor_points), per = n * n;
  const FloorPlane& plane = floor_planes()[i / per];
  FloorRow r;
  r.plane = plane.name;
  r.x = plane_axis(plane.x_param, o.floor_points)[(i % per) / n];
  r.y = plane_axis(plane.y_param, o.floor_points)[i % n];
  Config c = paper_law(base);
  *find_param(plane.x_param)->number(c) = r.x;
  *find_param(plane.y_param)->number(c) = r.y;
  const HoverChannelPoles poles = hover_channel_poles(c);
  r.abscissa = channel_abscissae(poles);
  r.fast_x = INFINITY;
  for (const auto& p : poles.x) r.fast_x = std::min(r.fast_x, p.real());
  const Vec3& target = c.target.final_target();
  r.estimate = linear_estimate(r.abscissa, target - c.init.q, c.sim.arrive_tol);
  r.flight = GridFlight::of(run_flight(c));
  return r;
}

}  // namespace

const std::vector<FloorPlane>& floor_planes() {
  static const std::vector<FloorPlane> planes{{"C1-mu", "gains.C1", "gains.mu"},
                                              {"C2-l2", "gains.C2", "gains.l2"}};
  return planes;
}

FloorResult floor_analysis(const StabilityOptions& o, const Config& base, engine::Context& ctx) {
  const Config c = paper_law(base);
  FloorResult r;
  r.box = search_box();
  r.best = best_over_box(c, r.box);
  r.base_abscissa = channel_abscissae(hover_channel_poles(c));
  r.delta = c.target.final_target() - c.init.q;
  r.flight_floor_s = flight_settling_floor_s(c);
  r.base_flight = GridFlight::of(run_flight(c));
  const std::size_t n = floor_planes().size() * static_cast<std::size_t>(o.floor_points * o.floor_points);
  r.rows = ctx.map<FloorRow>("floor", n, [&](std::size_t i) { return floor_row(o, base, i); });
  return r;
}

}  // namespace varp::studies
