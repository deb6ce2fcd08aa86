// The trap map of the stability study (stability.hpp): where the potential field of the VARP laws
// with repulsive obstacles (docs/obstacles.md) has local minima that catch the flight. Two maps for
// the base's obstacle layout: the outcome from every start of an N x N grid in the horizontal plane
// of init.q (a square of side trap_span centred on it), and from K initial yaws at init.q.
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "varp/lie/so3.hpp"
#include "varp/model/obstacles.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/text.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/studies/stability/row_text.hpp"
#include "varp/studies/stability/stability.hpp"

namespace varp::studies {

namespace {

constexpr double kTrapDeg = so3::kPi / 180.0;

const std::vector<std::string>& trap_outcome_names() {
  static const std::vector<std::string> n{"reached", "trapped", "collision", "other", "inside"};
  return n;
}

using row_text::num;
constexpr const char* kTrapsRow = "a traps row";
double tnumber(const std::string& s) { return row_text::number(s, kTrapsRow); }
std::optional<double> toptional(const std::string& s) { return row_text::optional_number(s, kTrapsRow); }

/// A start: its clearance and, outside every obstacle, the flight from it.
TrapRow trap_row(const Config& base, const Vec3& q0, double yaw_deg) {
  TrapRow r;
  r.q0 = q0;
  r.yaw_deg = yaw_deg;
  const Config cfg = trap_config(base, q0, yaw_deg);
  // The spheres this flight meets (random ones included: flight_obstacles, as its law and monitor).
  r.start_clearance = min_clearance(flight_obstacles(cfg), cfg.vehicle.body_radius, q0).m;
  if (!(r.start_clearance > 0.0)) {
    r.outcome = TrapOutcome::inside;
    return r;
  }
  const Summary s = run_flight(cfg);
  r.outcome = trap_outcome(s);
  r.status = s.status;
  r.time_to_target = s.time_to_target;
  r.final_distance = s.final_distance;
  r.t_end = s.t_end;
  if (s.min_clearance) r.min_clearance = s.min_clearance->m;
  return r;
}

void count_outcomes(const std::vector<TrapRow>& rows, std::array<std::size_t, 5>& c) {
  for (const auto& r : rows) ++c[static_cast<std::size_t>(r.outcome)];
}

}  // namespace

const char* to_string(TrapOutcome o) { return trap_outcome_names()[static_cast<std::size_t>(o)].c_str(); }

TrapOutcome trap_outcome(const Summary& s) {
  if (s.met_target()) return TrapOutcome::reached;
  if (s.status == FlightStatus::trapped) return TrapOutcome::trapped;
  if (s.status == FlightStatus::collision) return TrapOutcome::collision;
  return TrapOutcome::other;
}

std::string trap_header() {
  return "x,y,z,yaw_deg,start_clearance,outcome,status,time_to_target,final_distance,t_end,min_clearance";
}

std::string TrapRow::csv() const {
  const bool flown = outcome != TrapOutcome::inside;
  return text::join({num(q0.x()), num(q0.y()), num(q0.z()), num(yaw_deg),
                     std::isfinite(start_clearance) ? num(start_clearance) : std::string(), to_string(outcome),
                     flown ? to_string(status) : "", flown ? num(time_to_target) : "",
                     flown ? num(final_distance) : "", flown ? num(t_end) : "", flown ? num(min_clearance) : ""},
                    ",");
}

TrapRow TrapRow::from_text(std::string_view row) {
  const std::vector<std::string> f = text::split_fields(row, ',');
  if (f.size() != 11) throw std::runtime_error("stability: malformed traps row '" + std::string(row) + "'");
  TrapRow r;
  r.q0 = Vec3(tnumber(f[0]), tnumber(f[1]), tnumber(f[2]));
  r.yaw_deg = tnumber(f[3]);
  r.start_clearance = f[4].empty() ? std::numeric_limits<double>::infinity() : tnumber(f[4]);
  const auto& names = trap_outcome_names();
  std::size_t k = 0;
  while (k < names.size() && names[k] != f[5]) ++k;
  if (k == names.size()) throw std::runtime_error("stability: unknown trap outcome '" + f[5] + "' in a row");
  r.outcome = static_cast<TrapOutcome>(k);
  if (r.outcome != TrapOutcome::inside) {
    r.status = parse_flight_status(f[6], "stability traps row");
    r.time_to_target = toptional(f[7]);
    r.final_distance = tnumber(f[8]);
    r.t_end = tnumber(f[9]);
    r.min_clearance = toptional(f[10]);
  }
  return r;
}

std::vector<double> trap_axis(const StabilityOptions& o, double centre_m) {
  const SweepRange r{centre_m - 0.5 * o.trap_span, centre_m + 0.5 * o.trap_span, o.trap_grid, false};
  if (o.trap_grid == 1) return {centre_m};
  return r.values();
}

std::vector<double> trap_yaws(const StabilityOptions& o) {
  std::vector<double> v;
  for (int k = 0; k < o.trap_yaws; ++k) v.push_back(-180.0 + 360.0 * k / o.trap_yaws);
  return v;
}

Config trap_config(const Config& base, const Vec3& q0, double yaw_deg) {
  Config c = base;
  c.init.random = false;
  c.init.q = q0;
  if (yaw_deg != 0.0) c.init.rotvec = so3::Log(so3::Exp(yaw_deg * kTrapDeg * Vec3::UnitZ()) * so3::Exp(base.init.rotvec));
  return c;
}

TrapResult traps_analysis(const StabilityOptions& o, const Config& base_in, engine::Context& ctx) {
  // A trap map is of one layout, while the random draw follows init.q, which the map moves.
  const Config base = with_fixed_obstacles(base_in);
  TrapResult r;
  const Vec3 q0 = base.init.q;
  const std::vector<double> xs = trap_axis(o, q0.x()), ys = trap_axis(o, q0.y()), yaws = trap_yaws(o);
  r.grid = ctx.map<TrapRow>("traps", xs.size() * ys.size(), [&](std::size_t i) {
    return trap_row(base, Vec3(xs[i / ys.size()], ys[i % ys.size()], q0.z()), 0.0);
  });
  r.yaw = ctx.map<TrapRow>("traps_yaw", yaws.size(), [&](std::size_t i) { return trap_row(base, q0, yaws[i]); });
  count_outcomes(r.grid, r.grid_counts);
  count_outcomes(r.yaw, r.yaw_counts);
  return r;
}

}  // namespace varp::studies
