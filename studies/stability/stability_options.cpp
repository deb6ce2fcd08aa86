// The options of the stability study (stability.hpp): analyses, controller variants, ranges and
// axes, their parsers, validate_stability and the fingerprint.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "varp/control/hover_push.hpp"
#include "varp/control/repulsive_field.hpp"
#include "varp/integrators/scheme_info.hpp"
#include "varp/sim/flight_obstacles.hpp"
#include "varp/sim/linearize.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/stability/stability.hpp"
#include "varp/version.hpp"

namespace varp::studies {

namespace {

std::string squote(std::string_view s) { return "'" + std::string(s) + "'"; }

/// Strict: the whole text is one finite number.
bool to_number(std::string_view s, double& x) {
  s = text::trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(x);
}

bool to_int(std::string_view s, int& n) {
  s = text::trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
  return ec == std::errc() && p == s.data() + s.size();
}

/// Comma-separated names out of `valid` (duplicates dropped, order kept).
std::vector<std::string> parse_names(const std::string& opt, const std::string& list,
                                     const std::vector<std::string>& valid, const char* what) {
  std::vector<std::string> out;
  for (const auto& item : text::split_fields(list, ',')) {
    if (std::find(valid.begin(), valid.end(), item) == valid.end())
      throw ConfigError(opt + ": unknown " + what + " " + squote(item) + " (valid: " + text::join(valid) +
                        ")");
    if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
  }
  if (out.empty()) throw ConfigError(opt + ": empty list (valid: " + text::join(valid) + ")");
  return out;
}

/// The checks of a range that parse_sweep_range reads (text: the range as given, for messages).
void check_range(const std::string& opt, const SweepRange& r, const std::string& text) {
  if (r.lo > r.hi) throw ConfigError(opt + ": reversed range " + squote(text) + ": LO must not exceed HI");
  if (r.n < 1) throw ConfigError(opt + ": N must be at least 1, got " + std::to_string(r.n));
  if (r.n == 1 && r.lo != r.hi) throw ConfigError(opt + ": N = 1 needs LO = HI, got " + squote(text));
  if (r.n > 1 && r.lo == r.hi) throw ConfigError(opt + ": LO = HI needs N = 1, got " + squote(text));
  if (r.log && !(r.lo > 0.0)) throw ConfigError(opt + ": log spacing needs LO > 0, got " + squote(text));
}

/// The numeric registry parameter `name` of a grid axis.
const ParamSpec& axis_param(const std::string& opt, const std::string& name) {
  const ParamSpec* p = find_param(name);
  if (!p)
    throw ConfigError(opt + ": unknown parameter " + squote(name) +
                      " (a numeric parameter section.key, e.g. gains.C1; see 'varp stability --help')");
  if (!p->number) throw ConfigError(opt + ": " + squote(name) + " is not a numeric parameter");
  return *p;
}

std::vector<std::string> variant_names() {
  std::vector<std::string> v;
  for (const auto& c : controller_variants()) v.push_back(c.name);
  return v;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Analyses, variants, ranges
// ---------------------------------------------------------------------------------------------

const std::vector<std::string>& stability_analysis_names() {
  static const std::vector<std::string> names{"hover", "drag", "dt", "gains", "basin", "floor", "rate", "traps"};
  return names;
}

const char* to_string(StabilityAnalysis a) {
  return stability_analysis_names()[static_cast<std::size_t>(a)].c_str();
}

bool StabilityOptions::has(StabilityAnalysis a) const {
  return std::find(analyses.begin(), analyses.end(), a) != analyses.end();
}

std::vector<std::string> StabilityOptions::dt_schemes() const {
  return schemes.empty() ? default_study_schemes() : schemes;
}

const std::vector<ControllerVariant>& controller_variants() {
  static const std::vector<ControllerVariant> v{
      // eq. (67) as printed: the paper's law
      {"double-varp/world", "double-varp", Tau2Frame::world, true},
      // the frame-consistent tau_2 (the body-frame form of the world-frame vector eq. 67 adds)
      {"double-varp/body", "double-varp", Tau2Frame::body, true},
      // the R^3-VARP with a velocity term (VarpLaw, gains.kv): hover without drag
      {"double-varp-damped", "double-varp-damped", Tau2Frame::world, false},
      // eq. (36): the full dynamics replacement with its reference system (gains.kappa)
      {"so3-varp-full", "so3-varp-full", Tau2Frame::world, false},
      // Lee, Leok, McClamroch (2010) (tau2_frame does not enter)
      {"geometric-se3", "geometric-se3", Tau2Frame::world, false},
  };
  return v;
}

std::vector<ControllerVariant> default_variants() {
  std::vector<ControllerVariant> v;
  for (const auto& c : controller_variants())
    if (c.by_default) v.push_back(c);
  return v;
}

Config with_variant(const Config& base, const ControllerVariant& v) {
  Config c = base;
  v.apply(c);
  return c;
}

std::vector<double> SweepRange::values() const {
  std::vector<double> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double f = n == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(n - 1);
    const double x = log ? std::exp(std::log(lo) + f * (std::log(hi) - std::log(lo))) : lo + f * (hi - lo);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", x);
    v[static_cast<std::size_t>(i)] = std::strtod(buf, nullptr);
  }
  v.front() = lo;
  v.back() = hi;
  return v;
}

std::string SweepRange::text() const {
  return std::string(log ? "log:" : "") + format_number(lo) + ":" + format_number(hi) + ":" +
         std::to_string(n);
}

// ---------------------------------------------------------------------------------------------
// Parsers
// ---------------------------------------------------------------------------------------------

SweepRange parse_sweep_range(const std::string& opt, std::string_view text, bool log_flag, bool allow_log) {
  const std::string form = allow_log ? "'LO:HI:N' or 'log:LO:HI:N'" : "'LO:HI:N'";
  std::vector<std::string> parts = text::split_fields(text, ':');
  SweepRange r;
  r.log = log_flag;
  if (!parts.empty() && parts.front() == "log") {
    if (!allow_log) throw ConfigError(opt + ": log spacing is not available here, expected " + form);
    r.log = true;
    parts.erase(parts.begin());
  }
  if (parts.size() != 3 || !to_number(parts[0], r.lo) || !to_number(parts[1], r.hi) || !to_int(parts[2], r.n))
    throw ConfigError(opt + ": expected " + form + " (N points, ends included), got " + squote(text));
  check_range(opt, r, std::string(text));
  return r;
}

GridAxis parse_grid_axis(const std::string& opt, const std::string& text, bool log_flag) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw ConfigError(opt + ": expected PARAM=LO:HI:N (e.g. gains.C1=1:8:8), got " + squote(text));
  GridAxis a;
  a.param = axis_param(opt, std::string(text::trim(std::string_view(text).substr(0, eq)))).name;
  a.range = parse_sweep_range(opt, std::string_view(text).substr(eq + 1), log_flag, true);
  return a;
}

std::vector<double> parse_number_list(const std::string& opt, const std::string& list) {
  std::vector<double> v;
  for (const auto& item : text::split_fields(list, ',')) {
    double x = 0.0;
    if (!to_number(item, x))
      throw ConfigError(opt + ": expected comma-separated numbers, got " + squote(list));
    v.push_back(x);
  }
  return v;
}

std::vector<StabilityAnalysis> parse_analyses(const std::string& opt, const std::string& list) {
  const auto& all = stability_analysis_names();
  std::vector<StabilityAnalysis> out;
  for (const auto& n : parse_names(opt, list, all, "analysis"))
    out.push_back(static_cast<StabilityAnalysis>(std::find(all.begin(), all.end(), n) - all.begin()));
  return out;
}

std::vector<ControllerVariant> parse_variants(const std::string& opt, const std::string& list) {
  if (list.empty()) return default_variants();
  const std::vector<std::string> names = variant_names();
  std::vector<std::string> valid = names;
  valid.push_back("all");
  std::vector<ControllerVariant> out;
  const auto add = [&](const ControllerVariant& v) {
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  };
  for (const auto& n : parse_names(opt, list, valid, "variant"))
    for (const auto& v : controller_variants())
      if (n == "all" || v.name == n) add(v);
  return out;
}

std::vector<std::string> parse_schemes(const std::string& opt, const std::string& list) {
  return parse_names(opt, list.empty() ? text::join(default_study_schemes(), ",") : list, scheme_names(),
                     "scheme");
}

// ---------------------------------------------------------------------------------------------
// validate_stability, fingerprint
// ---------------------------------------------------------------------------------------------

double effective_dt_cap(const StabilityOptions& o, const Config& base) {
  return o.dt_cap > 0.0 ? o.dt_cap : std::min(2.0, base.sim.tf / 10.0);
}

double effective_rate_cap(const StabilityOptions& o, const Config& base) {
  return o.rate_cap > 0.0 ? o.rate_cap : std::min(2.0, base.sim.tf / 10.0);
}

double effective_rate_dt(const StabilityOptions& o, const Config& base) {
  return o.rate_dt > 0.0 ? o.rate_dt : base.sim.dt;
}

namespace {

/// What run_stability indexes by: non-empty lists of known names, well-formed ranges.
void check_lists(const StabilityOptions& o) {
  if (o.analyses.empty())
    throw ConfigError("--analyses: empty list (valid: " + text::join(stability_analysis_names()) + ")");
  if (o.variants.empty()) throw ConfigError("--variants: empty list");
  const auto& all = scheme_names();
  for (const auto& s : o.schemes)
    if (std::find(all.begin(), all.end(), s) == all.end())
      throw ConfigError("--schemes: unknown scheme " + squote(s) + " (valid: " + text::join(all) + ")");
  if (o.yaw.empty()) throw ConfigError("--yaw: expected comma-separated numbers, got ''");
  check_range("--drag-sweep", o.drag, o.drag.text());
  check_range("--tilt", o.tilt, o.tilt.text());
  check_range("--omega", o.omega, o.omega.text());
}

void check_dt(const StabilityOptions& o, const Config& base) {
  if (!(o.dt_tol > 0.0) || !std::isfinite(o.dt_tol))
    throw ConfigError("--dt-tol: must be positive, got " + format_number(o.dt_tol));
  if (!(o.dt_cap >= 0.0) || !std::isfinite(o.dt_cap))
    throw ConfigError("--dt-cap: must be 0 (min(2 s, sim.tf/10)) or positive, got " +
                      format_number(o.dt_cap));
  if (o.has(StabilityAnalysis::dt)) {
    const double cap = effective_dt_cap(o, base);
    if (!(cap >= base.sim.dt) || cap > base.sim.tf)
      throw ConfigError("--dt-cap: the cap " + format_number(cap) + " s must lie in [sim.dt, sim.tf] = [" +
                        format_number(base.sim.dt) + ", " + format_number(base.sim.tf) + "]");
    const auto& all = scheme_names();
    if (std::find(all.begin(), all.end(), o.ref_scheme) == all.end())
      throw std::runtime_error("the reference scheme " + o.ref_scheme + " is not available");
    if (o.ref_divisor < 1) throw std::runtime_error("the reference step divisor must be at least 1");
    // The steps tried reach sim.dt > 1 / rate, where a fixed-step scheme would cut every step at the
    // samples, and the prediction is the continuous loop's: the analysis is of the continuous law.
    if (base.controller.rate > 0.0)
      throw ConfigError("--controller.rate: the step analysis (--analyses dt) varies sim.dt of the continuous "
                        "law (a sampled controller caps sim.dt at 1 / rate and changes the loop), got " +
                        format_number(base.controller.rate) +
                        " Hz; leave out --controller.rate (the control period has its own analysis, "
                        "--analyses rate)");
  }
  if (!(o.dt_rel > 0.0 && o.dt_rel <= 1.0))
    throw ConfigError("--dt-rel: must be in (0, 1], got " + format_number(o.dt_rel));
}

void check_rate(const StabilityOptions& o, const Config& base) {
  if (!(o.rate_cap >= 0.0) || !std::isfinite(o.rate_cap))
    throw ConfigError("--rate-cap: must be 0 (min(2 s, sim.tf/10)) or positive, got " + format_number(o.rate_cap));
  if (!(o.rate_rel > 0.0 && o.rate_rel <= 1.0))
    throw ConfigError("--rate-rel: must be in (0, 1], got " + format_number(o.rate_rel));
  if (!(o.rate_dt >= 0.0) || !std::isfinite(o.rate_dt))
    throw ConfigError("--rate-dt: must be 0 (sim.dt) or positive, got " + format_number(o.rate_dt));
  if (!o.has(StabilityAnalysis::rate)) return;
  // The prediction linearises a noiseless loop in still air at hover, and noise or gusts would keep
  // the flights' envelopes from decaying: refused rather than flown.
  const SensorOptions& n = base.sensor;
  const WindOptions& w = base.wind;
  const char* offending = n.position_sigma > 0.0             ? "sensor.position_sigma"
                          : n.velocity_sigma > 0.0           ? "sensor.velocity_sigma"
                          : n.attitude_sigma > 0.0           ? "sensor.attitude_sigma"
                          : n.rate_sigma > 0.0               ? "sensor.rate_sigma"
                          : w.mean != Vec3::Zero()           ? "wind.mean"
                          : w.turbulence != Turbulence::none ? "wind.turbulence"
                                                             : nullptr;
  if (offending)
    throw ConfigError("--" + std::string(offending) + ": " + find_param(offending)->get(base) +
                      ": the control-period analysis (--analyses rate) flies noiseless flights in still air, "
                      "as its prediction (the linearisation at hover) has neither sensor noise nor wind; leave "
                      "out --sensor.* and --wind.*");
  const double cap = effective_rate_cap(o, base);
  if (!(cap >= base.sim.dt) || cap > base.sim.tf)
    throw ConfigError("--rate-cap: the cap " + format_number(cap) + " s must lie in [sim.dt, sim.tf] = [" +
                      format_number(base.sim.dt) + ", " + format_number(base.sim.tf) + "]");
  if (effective_rate_dt(o, base) > base.sim.dt)
    throw ConfigError("--rate-dt: the flights' step " + format_number(effective_rate_dt(o, base)) +
                      " s must not exceed the first period tried, sim.dt = " + format_number(base.sim.dt) + " s");
}

/// The axes: numeric parameters, distinct, and (for gains) every grid value a valid configuration.
void check_axes(const StabilityOptions& o, const Config& base) {
  const ParamSpec& px = axis_param("--x", o.x.param);
  const ParamSpec& py = axis_param("--y", o.y.param);
  check_range("--x", o.x.range, o.x.range.text());
  check_range("--y", o.y.range, o.y.range.text());
  if (&px == &py) throw ConfigError("--y: the same parameter as --x (" + px.name + ")");
  if (!o.has(StabilityAnalysis::gains)) return;
  for (const auto& [axis, p, opt] : {std::tuple{&o.x, &px, "--x"}, std::tuple{&o.y, &py, "--y"}})
    for (const double val : axis->range.values()) {
      Config c = base;
      *p->number(c) = val;
      try {
        validate(c);
      } catch (const ConfigError& e) {
        throw ConfigError(std::string(opt) + ": " + p->name + " = " + format_number(val) + ": " + e.what());
      }
    }
}

/// The trap map's grid: sizes, span, and a layout to map (obstacles, or forbidden attitudes).
void check_traps(const StabilityOptions& o, const Config& base) {
  if (!(o.trap_grid >= 1 && o.trap_grid <= 201))
    throw ConfigError("--trap-grid: must be in [1, 201], got " + std::to_string(o.trap_grid));
  if (!(o.trap_span > 0.0) || !std::isfinite(o.trap_span))
    throw ConfigError("--trap-span: must be positive (m), got " + format_number(o.trap_span));
  if (!(o.trap_yaws >= 1 && o.trap_yaws <= 360))
    throw ConfigError("--trap-yaws: must be in [1, 360], got " + std::to_string(o.trap_yaws));
  if (o.has(StabilityAnalysis::traps) && !base.repulsive())
    throw ConfigError(
        "--analyses: traps needs obstacles (obstacles.spheres) or forbidden attitudes (attitude.forbidden): "
        "a purely attractive field has no stationary point but the target (e.g. --scenario obstacle-trap)");
  // The map's outcome trapped is the flight monitor's, which weighs the spheres' push against the
  // attraction: forbidden attitudes alone can never give it.
  if (o.has(StabilityAnalysis::traps) && flight_obstacles(base).empty())
    throw ConfigError(
        "--obstacles.spheres: the trap map (--analyses traps) needs spheres (obstacles.spheres or "
        "obstacles.random_count): its outcome trapped weighs the spheres' repulsion against the attraction, "
        "so with forbidden attitudes only (attitude.forbidden) no start could be trapped");
}

/// The analyses that linearise at hover need hover at the target to be an equilibrium: the spheres'
/// push there, |f_rep(q_t)| / C2 in metres (hover_push.hpp; the trapped check's and the throttle's
/// measure), within kHoverPushFraction * sim.arrive_tol. The message names the option of the sphere
/// that pushes hardest. (Forbidden attitudes near level are refused by validate().)
void check_hover_push(const StabilityOptions& o, const Config& base) {
  if (!(o.has(StabilityAnalysis::hover) || o.has(StabilityAnalysis::drag) || o.has(StabilityAnalysis::dt) ||
        o.has(StabilityAnalysis::rate)))
    return;
  const Config c = hover_config(base);  // the configuration the analyses linearise
  const std::vector<Sphere> spheres = flight_obstacles(c);
  const double br = c.vehicle.body_radius, tol = kHoverPushFraction * c.sim.arrive_tol;
  const double push_m = obstacle_push(spheres, br, c.target.q).norm() / c.gains.C2;
  if (!(push_m > tol)) return;
  std::size_t j = 0;
  for (std::size_t k = 1; k < spheres.size(); ++k)
    if (obstacle_push({spheres[k]}, br, c.target.q).norm() > obstacle_push({spheres[j]}, br, c.target.q).norm()) j = k;
  const auto vec3_text = [](const Vec3& v) {
    return format_number(v.x()) + "," + format_number(v.y()) + "," + format_number(v.z());
  };
  const std::size_t configured = base.obstacles.spheres.size();  // hover_config fixes the random ones after them
  const std::string which = j < configured ? "--obstacles.spheres: item " + std::to_string(j + 1)
                                           : "--obstacles.random_count: random sphere " +
                                                 std::to_string(j - configured + 1) + ", drawn for sim.seed = " +
                                                 std::to_string(base.sim.seed);
  throw ConfigError(which + " (centre " + vec3_text(spheres[j].c_W) + ", radius " +
                    format_number(spheres[j].radius_m) + " m) pushes at the hover point target.q = " +
                    vec3_text(c.target.q) + ": the spheres' equivalent displacement |f_rep| / gains.C2 = " +
                    text_number(push_m, 4) + " m exceeds sim.arrive_tol / 2 = " + format_number(tol) +
                    " m, so hover at the target is no equilibrium and the analyses that linearise there "
                    "(--analyses hover, drag, dt, rate) do not apply; move the sphere away from the target or "
                    "shorten its range (obstacles.lr)" +
                    (j < configured ? std::string() : std::string(", or raise obstacles.random_keep_out")));
}

}  // namespace

void validate_stability(const StabilityOptions& o, const Config& base) {
  check_lists(o);
  if (!(o.fd_step > 0.0 && o.fd_step < 0.1))
    throw ConfigError("--fd-step: must be in (0, 0.1), got " + format_number(o.fd_step));
  if (!(o.drag.lo >= 0.0)) throw ConfigError("--drag-sweep: drag must be non-negative, got " + o.drag.text());
  check_dt(o, base);
  check_rate(o, base);
  check_axes(o, base);
  for (const auto& v : o.variants) validate(with_variant(base, v));
  if (!(o.floor_points >= 2 && o.floor_points <= 201))
    throw ConfigError("--floor-points: must be in [2, 201], got " + std::to_string(o.floor_points));
  check_traps(o, base);
  check_hover_push(o, base);
  if (o.has(StabilityAnalysis::floor) && !(base.vehicle.drag.minCoeff() > 0.0))
    throw ConfigError("--analyses: floor needs vehicle.drag > 0 in every axis, got " +
                      find_param("vehicle.drag")->get(base) +
                      ": without drag the paper's law has no decaying slow mode at hover (see --analyses drag)");
}

std::string stability_fingerprint(const StabilityOptions& o, const Config& base) {
  std::vector<std::string> analyses;
  for (const auto a : o.analyses) analyses.emplace_back(to_string(a));
  std::ostringstream f;
  // The row format of the partial logs (drag crossings and grid flights with their success
  // flags): a partial run of an older format is refused as another configuration.
  f << "varp stability " << VARP_VERSION << " rows 2\n";
  f << "analyses=" << text::join(analyses, ",") << "\n";
  f << "variants=";
  for (const auto& v : o.variants) f << v.name << ";";
  f << "\nfd_step=" << format_number(o.fd_step) << "\ndrag_sweep=" << o.drag.text() << "\n";
  f << "schemes=" << text::join(o.dt_schemes(), ",") << "\ndt_tol=" << format_number(o.dt_tol)
    << "\ndt_cap=" << format_number(o.dt_cap) << "\ndt_rel=" << format_number(o.dt_rel)
    << "\nref=" << o.ref_scheme << "/" << o.ref_divisor << "\n";
  f << "x=" << o.x.text() << "\ny=" << o.y.text() << "\n";
  f << "tilt=" << o.tilt.text() << "\nomega=" << o.omega.text() << "\nyaw=";
  for (const double y : o.yaw) f << format_number(y) << ",";
  f << "\nfloor_points=" << o.floor_points;
  f << "\nrate_cap=" << format_number(o.rate_cap) << "\nrate_rel=" << format_number(o.rate_rel)
    << "\nrate_dt=" << format_number(o.rate_dt);
  if (o.has(StabilityAnalysis::traps))
    f << "\ntrap_grid=" << o.trap_grid << "\ntrap_span=" << format_number(o.trap_span)
      << "\ntrap_yaws=" << o.trap_yaws;
  f << "\nseed=" << o.seed << "\n";
  f << "all_schemes=" << text::join(scheme_names(), ",") << "\n";
  f << to_ini(base);
  return f.str();
}

}  // namespace varp::studies
