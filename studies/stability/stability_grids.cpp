// The flight grids of the stability study (stability.hpp): gains (two numeric parameters, per
// variant) and basin (initial tilt x angular speed x yaw, per variant).
#include "varp/lie/so3.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/stability/stability.hpp"

namespace varp::studies {

namespace {

constexpr double kDeg = so3::kPi / 180.0;

/// Item i of the gain map: variant i / (nx ny), then x, then y.
GainRow gain_row(const StabilityOptions& o, const Config& base, std::size_t i) {
  const auto xs = o.x.range.values(), ys = o.y.range.values();
  const std::size_t per = xs.size() * ys.size();
  const ControllerVariant& var = o.variants[i / per];
  GainRow r;
  r.law = var.law;
  r.tau2_frame = var.tau2_frame;
  r.x = xs[(i % per) / ys.size()];
  r.y = ys[i % ys.size()];
  Config c = with_variant(base, var);
  *find_param(o.x.param)->number(c) = r.x;
  *find_param(o.y.param)->number(c) = r.y;
  r.flight = GridFlight::of(run_flight(c));
  return r;
}

/// Item i of the basin: variant, then yaw, then tilt, then omega.
BasinRow basin_row(const StabilityOptions& o, const Config& base, std::size_t i) {
  const auto ts = o.tilt.values(), ws = o.omega.values();
  const std::size_t per_yaw = ts.size() * ws.size(), per_var = per_yaw * o.yaw.size();
  const ControllerVariant& var = o.variants[i / per_var];
  BasinRow r;
  r.law = var.law;
  r.tau2_frame = var.tau2_frame;
  r.yaw_deg = o.yaw[(i % per_var) / per_yaw];
  r.tilt_deg = ts[(i % per_yaw) / ws.size()];
  r.omega = ws[i % ws.size()];
  r.flight = GridFlight::of(run_flight(basin_config(base, var, r.yaw_deg, r.tilt_deg, r.omega)));
  return r;
}

}  // namespace

GainMapResult gain_map_analysis(const StabilityOptions& o, const Config& base, engine::Context& ctx) {
  GainMapResult r;
  r.x_param = o.x.param;
  r.y_param = o.y.param;
  const std::size_t n =
      o.variants.size() * static_cast<std::size_t>(o.x.range.n) * static_cast<std::size_t>(o.y.range.n);
  r.rows = ctx.map<GainRow>("gains", n, [&](std::size_t i) { return gain_row(o, base, i); });
  for (const auto& row : r.rows) r.settled += row.flight.met_target;
  return r;
}

Config basin_config(const Config& base, const ControllerVariant& v, double yaw_deg, double tilt_deg,
                    double omega) {
  Config c = with_variant(base, v);
  c.init.random = false;
  c.init.rotvec =
      so3::Log(so3::Exp(yaw_deg * kDeg * Vec3::UnitZ()) * so3::Exp(tilt_deg * kDeg * Vec3::UnitX()));
  c.init.omega = omega * Vec3::UnitX();
  return c;
}

BasinResult basin_analysis(const StabilityOptions& o, const Config& base, engine::Context& ctx) {
  BasinResult r;
  const std::size_t n = o.variants.size() * o.yaw.size() * static_cast<std::size_t>(o.tilt.n) *
                        static_cast<std::size_t>(o.omega.n);
  r.rows = ctx.map<BasinRow>("basin", n, [&](std::size_t i) { return basin_row(o, base, i); });
  for (const auto& row : r.rows) r.successes += row.flight.met_target_within_limits;
  return r;
}

}  // namespace varp::studies
