// `varp stability`: where the double-VARP closed loop (and the other laws of controller.law) is
// stable, five analyses (--analyses):
//   hover  the closed-loop Jacobian at the hover equilibrium of every selected controller variant
//          (--variants: the paper's law in both tau2 frames by default; double-varp-damped,
//          so3-varp-full, geometric-se3 by name or with `all`) on controller.plant, its
//          eigenvalues and spectral abscissa (hover.json);
//   drag   the spectral abscissa against an isotropic drag Gamma = g I, and the configured drag, with
//          the zero crossing located by bisection (drag_sweep.csv, drag_crossing.json);
//   dt     the largest stable step of every fixed-step scheme, by doubling then bisection on a
//          pass/fail criterion against a fine reference flight (max_dt.csv);
//   gains  a grid over two numeric parameters, per variant (gain_map.csv);
//   basin  a grid of initial tilt x angular speed x yaw, per variant (basin.csv).
// Every list of evaluations goes through study::Evaluator (parallel, resumable, MPI), so the
// outputs are identical for any --jobs and rank count.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <complex>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "catalog.hpp"
#include "cli.hpp"
#include "flight.hpp"
#include "linearize.hpp"
#include "output.hpp"
#include "params.hpp"
#include "simulate.hpp"
#include "studies.hpp"
#include "study.hpp"
#include "text.hpp"
#include "varp/integrators/integrate.hpp"
#include "varp/integrators/registry.hpp"

namespace varp {

namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Option parsing
// ---------------------------------------------------------------------------------------------

const std::vector<std::string>& analysis_names() {
  static const std::vector<std::string> names{"hover", "drag", "dt", "gains", "basin"};
  return names;
}

std::string joined(const std::vector<std::string>& v, const char* sep = ", ") { return text::join(v, sep); }
using text::trim;
std::vector<std::string> split(std::string_view s, char sep) { return text::split_fields(s, sep); }

std::string squote(std::string_view s) { return "'" + std::string(s) + "'"; }

/// Strict: the whole text is one finite number.
bool to_number(std::string_view s, double& x) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(x);
}

bool to_int(std::string_view s, int& n) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
  return ec == std::errc() && p == s.data() + s.size();
}

/// "lo:hi:n" (n points, both ends included), or "log:lo:hi:n" (geometric spacing).
struct Range {
  double lo = 0.0, hi = 0.0;
  int n = 1;
  bool log = false;

  /// The n points, each rounded to 12 significant digits (0.03, not 0.030000000000000006, so
  /// that the values read back from a CSV are the values flown).
  std::vector<double> values() const {
    std::vector<double> v(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double f = n == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(n - 1);
      const double x =
          log ? std::exp(std::log(lo) + f * (std::log(hi) - std::log(lo))) : lo + f * (hi - lo);
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.12g", x);
      v[static_cast<std::size_t>(i)] = std::strtod(buf, nullptr);
    }
    v.front() = lo;  // the ends exactly as given
    v.back() = hi;
    return v;
  }
  std::string text() const {
    return std::string(log ? "log:" : "") + format_number(lo) + ":" + format_number(hi) + ":" +
           std::to_string(n);
  }
};

Range parse_range(const std::string& opt, std::string_view text, bool log_flag, bool allow_log) {
  const std::string form = allow_log ? "'LO:HI:N' or 'log:LO:HI:N'" : "'LO:HI:N'";
  std::vector<std::string> parts = split(text, ':');
  Range r;
  r.log = log_flag;
  if (!parts.empty() && parts.front() == "log") {
    if (!allow_log) throw ConfigError(opt + ": log spacing is not available here, expected " + form);
    r.log = true;
    parts.erase(parts.begin());
  }
  if (parts.size() != 3 || !to_number(parts[0], r.lo) || !to_number(parts[1], r.hi) || !to_int(parts[2], r.n))
    throw ConfigError(opt + ": expected " + form + " (N points, ends included), got " + squote(text));
  if (r.lo > r.hi)
    throw ConfigError(opt + ": reversed range " + squote(text) + ": LO must not exceed HI");
  if (r.n < 1) throw ConfigError(opt + ": N must be at least 1, got " + std::to_string(r.n));
  if (r.n == 1 && r.lo != r.hi)
    throw ConfigError(opt + ": N = 1 needs LO = HI, got " + squote(text));
  if (r.n > 1 && r.lo == r.hi)
    throw ConfigError(opt + ": LO = HI needs N = 1, got " + squote(text));
  if (r.log && !(r.lo > 0.0))
    throw ConfigError(opt + ": log spacing needs LO > 0, got " + squote(text));
  return r;
}

/// --x / --y: "section.key=RANGE" over a numeric registry parameter.
struct Axis {
  const ParamSpec* param = nullptr;
  Range range;
  std::string text() const { return param->name + "=" + range.text(); }
};

Axis parse_axis(const std::string& opt, const std::string& text, bool log_flag) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw ConfigError(opt + ": expected PARAM=LO:HI:N (e.g. gains.C1=1:8:8), got " + squote(text));
  const std::string name(trim(std::string_view(text).substr(0, eq)));
  Axis a;
  a.param = find_param(name);
  if (!a.param)
    throw ConfigError(opt + ": unknown parameter " + squote(name) +
                      " (a numeric parameter section.key, e.g. gains.C1; see 'varp stability --help')");
  if (!a.param->number)
    throw ConfigError(opt + ": " + squote(name) + " is not a numeric parameter");
  a.range = parse_range(opt, std::string_view(text).substr(eq + 1), log_flag, true);
  return a;
}

std::vector<double> parse_number_list(const std::string& opt, const std::string& text) {
  std::vector<double> v;
  for (const auto& item : split(text, ',')) {
    double x = 0.0;
    if (!to_number(item, x))
      throw ConfigError(opt + ": expected comma-separated numbers, got " + squote(text));
    v.push_back(x);
  }
  return v;
}

/// Comma-separated names out of `valid` (duplicates dropped, order kept).
std::vector<std::string> parse_names(const std::string& opt, const std::string& text,
                                     const std::vector<std::string>& valid, const char* what) {
  std::vector<std::string> out;
  for (const auto& item : split(text, ',')) {
    if (std::find(valid.begin(), valid.end(), item) == valid.end())
      throw ConfigError(opt + ": unknown " + what + " " + squote(item) + " (valid: " + joined(valid) + ")");
    if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
  }
  if (out.empty()) throw ConfigError(opt + ": empty list (valid: " + joined(valid) + ")");
  return out;
}

/// Text for a CSV cell: no separators or line breaks.
std::string csv_text(std::string s) {
  for (char& c : s)
    if (c == ',' || c == '\n' || c == '\r') c = ';';
  return s;
}

std::string opt_number(const std::optional<double>& x) { return x ? csv_number(*x) : std::string(); }

std::string join_row(const std::vector<std::string>& cells) { return joined(cells, ","); }

std::string csv_document(const std::string& header, const std::vector<std::string>& rows) {
  std::string s = header + "\n";
  for (const auto& r : rows) s += r + "\n";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Flights
// ---------------------------------------------------------------------------------------------

/// Keeps the position of the last recorded row: the final state of a flight (or where it stopped).
class LastPosition final : public TrajectorySink {
 public:
  void row(const FlightSample& s) override { q_final = q(s.x); }
  Vec3 q_final = Vec3::Zero();
};

struct FlightResult {
  Summary sum;
  Vec3 q_final = Vec3::Zero();
};

FlightResult fly(const Config& cfg) {
  LastPosition sink;
  FlightResult r;
  r.sum = run_flight(cfg, &sink);
  r.q_final = sink.q_final;
  return r;
}

/// Whether `scheme` steps with a fixed step, observed: over an event-free span a fixed-step scheme
/// visits exactly the uniform grid a + i (b - a) / n of integrate_const, n = steps_for_span(b - a,
/// dt); an adaptive scheme (error control, its own step sequence) does not. The fallback for a
/// scheme missing from the registry's scheme_info table.
bool observed_fixed_step(const std::string& scheme, const Config& base) {
  Config c = hover_config(base);
  DoubleVarpLoop loop = make_loop(c);
  State x = initial_state(c);
  q(x) = c.target.q + Vec3(1.0, -0.5, 0.3);  // off the equilibrium: a non-trivial field
  W(x) = Vec3(0.2, -0.1, 0.05);
  IntegratorOptions o;
  o.dt = 0.0123;
  o.dt_max = 10.0;
  o.rtol = c.sim.rtol;
  o.atol = c.sim.atol;
  o.dt_min = c.sim.dt_min;
  o.psi_max = c.sim.psi_max;
  const double tf = 0.5;
  std::vector<double> times;
  try {
    run_scheme(scheme, loop, x, 0.0, tf, o, [&](double t, const State&) {
      times.push_back(t);
      return true;
    });
  } catch (const IntegratorFailure&) {
    return false;
  }
  const std::size_t n = steps_for_span(tf, o.dt);
  if (times.size() != n + 1) return false;
  const double h = tf / static_cast<double>(n);
  for (std::size_t i = 0; i <= n; ++i)
    if (std::fabs(times[i] - static_cast<double>(i) * h) > 1e-12) return false;
  return true;
}

/// Whether `scheme` steps with a fixed step: the registry's scheme_info, or observed.
bool is_fixed_step(const std::string& scheme, const Config& base) {
  try {
    return !scheme_info(scheme).adaptive;
  } catch (const std::invalid_argument&) {
    return observed_fixed_step(scheme, base);
  }
}

// ---------------------------------------------------------------------------------------------
// The analyses' settings
// ---------------------------------------------------------------------------------------------

struct Settings {
  std::vector<std::string> analyses;
  std::vector<ControllerVariant> variants;
  double fd_step = kJacobianStep;
  Range drag;
  // dt
  std::vector<std::string> schemes;
  double dt_tol = 0.05, dt_cap = 0.0, dt_rel = 0.01;
  std::string ref_scheme = "rkmk4";
  int ref_divisor = 16;
  // gains
  Axis x, y;
  // basin
  Range tilt, omega;
  std::vector<double> yaw;
  // common
  study::CommonStudyOptions common;

  bool has(const std::string& a) const {
    return std::find(analyses.begin(), analyses.end(), a) != analyses.end();
  }
};

constexpr double kCrossingTol = 1e-6;  // drag crossing: bisection to this width (kg/s)
constexpr double kDeg = so3::kPi / 180.0;

std::string settings_fingerprint(const Settings& s, const Config& base) {
  std::ostringstream f;
  f << "varp stability " << VARP_VERSION << "\n";
  f << "analyses=" << joined(s.analyses, ",") << "\n";
  f << "variants=";
  for (const auto& v : s.variants) f << v.name << ";";
  f << "\nfd_step=" << format_number(s.fd_step) << "\ndrag_sweep=" << s.drag.text() << "\n";
  f << "schemes=" << joined(s.schemes, ",") << "\ndt_tol=" << format_number(s.dt_tol)
    << "\ndt_cap=" << format_number(s.dt_cap) << "\ndt_rel=" << format_number(s.dt_rel)
    << "\nref=" << s.ref_scheme << "/" << s.ref_divisor << "\n";
  f << "x=" << s.x.text() << "\ny=" << s.y.text() << "\n";
  f << "tilt=" << s.tilt.text() << "\nomega=" << s.omega.text() << "\nyaw=";
  for (const double y : s.yaw) f << format_number(y) << ",";
  f << "\nseed=" << s.common.seed << "\n";
  f << "all_schemes=" << joined(scheme_names(), ",") << "\n";
  f << to_ini(base);
  return f.str();
}

// ---------------------------------------------------------------------------------------------
// hover, drag
// ---------------------------------------------------------------------------------------------

/// Channel of a hover eigenvector (delta = (dtheta, dW, dq, dv, dz, dw), HoverLayout): at hover
/// every law's closed loop decouples into horizontal channels (roll/pitch with horizontal
/// position), yaw and vertical; the label is the channel carrying most of the eigenvector.
/// so3-varp-full's reference states (de, dW_m) split by axis like dtheta, dW (x, y horizontal,
/// z yaw); the motor speeds dw by the orthonormal rotor combinations of the allocation (eq. 49):
/// (w1 - w3)/sqrt2, (w2 - w4)/sqrt2 (pitch, roll: horizontal), (-w1 + w2 - w3 + w4)/2 (yaw),
/// (w1 + w2 + w3 + w4)/2 (collective: vertical).
std::string mode_label(const Eigen::VectorXcd& v, const HoverLayout& l) {
  if (v.size() != l.dim()) return "";
  const auto w = [&](std::initializer_list<int> idx) {
    double s = 0.0;
    for (const int i : idx) s += std::norm(v[i]);
    return s;
  };
  double horiz = w({0, 1, 3, 4, 6, 7, 9, 10}), yaw = w({2, 5}), vert = w({8, 11});
  for (int k = 0; k + 3 <= l.reference; k += 3) {  // 3-vectors in body axes
    horiz += std::norm(v[12 + k]) + std::norm(v[12 + k + 1]);
    yaw += std::norm(v[12 + k + 2]);
  }
  if (l.motors == 4) {
    const int m = 12 + l.reference;
    const auto c = [&](double a, double b, double cc, double d) {
      return std::norm(a * v[m] + b * v[m + 1] + cc * v[m + 2] + d * v[m + 3]);
    };
    horiz += 0.5 * (c(1, 0, -1, 0) + c(0, 1, 0, -1));
    yaw += 0.25 * c(-1, 1, -1, 1);
    vert += 0.25 * c(1, 1, 1, 1);
  }
  if (horiz >= yaw && horiz >= vert) return "horizontal";
  return yaw >= vert ? "yaw" : "vertical";
}

/// A spectral abscissa within this of 0 is marginal: eigenvalues on the imaginary axis to the
/// accuracy of the finite-difference Jacobian (entries to ~1e-10 at h = 1e-5, linearize.hpp;
/// so3-varp-full's undamped reference error e'' = -kappa e, README "Plants and control laws", sits
/// there on the ideal plant). Neither stable nor unstable, and no drag crossing is claimed
/// through such a point.
constexpr double kMarginalTol = 1e-6;

/// -1 stable, 0 marginal, +1 unstable.
int stability_sign(double abscissa) {
  if (abscissa > kMarginalTol) return 1;
  if (abscissa < -kMarginalTol) return -1;
  return 0;
}

Config with_variant(const Config& base, const ControllerVariant& v) {
  Config c = base;
  v.apply(c);
  return c;
}

Config with_drag(const Config& base, const Vec3& drag) {
  Config c = base;
  c.vehicle.drag = drag;
  return c;
}

double hover_abscissa(const Config& cfg, double h) { return spectrum(hover_jacobian(cfg, h)).abscissa; }

std::string hover_json(const Config& base, const Settings& s, std::vector<std::string>& summary) {
  JsonWriter j;
  j.begin_object();
  j.key("equilibrium").begin_object();
  j.key("R").value("I");
  const State eq = hover_equilibrium(base);
  j.key("W").numbers(W(eq).data(), 3);
  const Vec3 qe = q(eq);
  j.key("q").numbers(qe.data(), 3);
  j.key("v").numbers(v(eq).data(), 3);
  j.end_object();
  j.key("coordinates")
      .value("delta = (dtheta, dW, dq, dv) in R^12, R = Exp(dtheta), dtheta' = dexp^-1(dtheta) W; "
             "jacobian[i][j] = dF_i/ddelta_j");
  j.key("method").value("central finite differences");
  j.key("fd_step").value(s.fd_step);
  j.key("drag").numbers(base.vehicle.drag.data(), 3);
  j.key("gains").begin_object();
  Config tmp = base;
  for (const auto& p : param_table())
    if (p.section() == "gains" && p.number) j.key(p.key()).value(*p.number(tmp));
  j.end_object();
  j.key("variants").begin_array();
  for (const auto& var : s.variants) {
    const Config c = with_variant(base, var);
    const HoverLayout layout = hover_layout(c);
    const Eigen::MatrixXd A = hover_jacobian(c, s.fd_step);
    const Spectrum sp = spectrum(A, true);
    const int sign = stability_sign(sp.abscissa);
    j.begin_object();
    j.key("name").value(var.name);
    j.key("law").value(var.law);
    j.key("tau2_frame").value(tau2_frame_text(var.tau2_frame));
    // The header's coordinates are the 12 of the quadcopter on the ideal plant; a system with
    // more states (reference system, motors) or another plant says which.
    if (layout.dim() != 12 || c.controller.plant != "ideal") {
      j.key("plant").value(c.controller.plant);
      j.key("coordinates").value(layout.coordinates());
    }
    j.key("residual").value(hover_residual(c));
    j.key("spectral_abscissa").value(sp.abscissa);
    j.key("stable").value(sign < 0);
    if (sign == 0) j.key("marginal").value(true);  // |abscissa| <= kMarginalTol
    j.key("eigenvalues").begin_array();
    for (const auto& e : sp.eigenvalues) {
      const double re_im[2] = {e.real(), e.imag()};
      j.numbers(re_im, 2);
    }
    j.end_array();
    j.key("modes").begin_array(true);
    for (const auto& ev : sp.eigenvectors) j.value(mode_label(ev, layout));
    j.end_array();
    j.key("jacobian").begin_array();
    for (Eigen::Index r = 0; r < A.rows(); ++r) {
      const Eigen::VectorXd row = A.row(r).transpose();
      j.numbers(row.data(), static_cast<std::size_t>(row.size()));
    }
    j.end_array();
    j.end_object();
    summary.push_back("hover " + var.name + ": spectral abscissa " + text_number(sp.abscissa) + " (" +
                      (sp.eigenvectors.empty() ? "" : mode_label(sp.eigenvectors.front(), layout)) + " mode" +
                      (sign == 0 ? ", marginal" : "") + ")");
  }
  j.end_array();
  j.end_object();
  return j.str();
}

const char* kDragHeader = "variant,kind,gamma,drag_x,drag_y,drag_z,spectral_abscissa,lead_re,lead_im,lead_mode";

std::string drag_row(const Config& base, const Settings& s, std::size_t i) {
  const std::size_t per = static_cast<std::size_t>(s.drag.n) + 1;
  const ControllerVariant& var = s.variants[i / per];
  const std::size_t k = i % per;
  const bool configured = k == static_cast<std::size_t>(s.drag.n);
  const double g = configured ? 0.0 : s.drag.values()[k];
  const Vec3 drag = configured ? base.vehicle.drag : Vec3::Constant(g);
  const Config c = with_drag(with_variant(base, var), drag);
  const Spectrum sp = spectrum(hover_jacobian(c, s.fd_step), true);
  const HoverLayout layout = hover_layout(c);
  return join_row({var.name, configured ? "configured" : "isotropic", configured ? "" : format_number(g),
                   format_number(drag.x()), format_number(drag.y()), format_number(drag.z()),
                   csv_number(sp.abscissa), csv_number(sp.eigenvalues.front().real()),
                   csv_number(sp.eigenvalues.front().imag()), mode_label(sp.eigenvectors.front(), layout)});
}

/// The first sign change of the abscissa between neighbouring points of the isotropic sweep, both
/// off the marginal band (stability_sign), bisected to kCrossingTol.
/// Row: found, lo, hi, a(lo), a(hi), sweep_lo, sweep_hi, sign_changes (exact numbers); without a
/// change: 0, six empty cells, 0, then min and max of the abscissa over the sweep and the number of
/// marginal points.
std::string crossing_row(const Config& base, const Settings& s, std::size_t i) {
  const Config c = with_variant(base, s.variants[i]);
  const auto a = [&](double g) { return hover_abscissa(with_drag(c, Vec3::Constant(g)), s.fd_step); };
  const std::vector<double> gs = s.drag.values();
  std::vector<double> as;
  for (const double g : gs) as.push_back(a(g));
  int changes = 0, marginal = 0;
  std::optional<std::size_t> first;
  for (std::size_t k = 0; k < gs.size(); ++k) {
    if (stability_sign(as[k]) == 0) ++marginal;
    if (k + 1 < gs.size() && stability_sign(as[k]) * stability_sign(as[k + 1]) < 0) {
      ++changes;
      if (!first) first = k;
    }
  }
  if (!first) {
    const auto [mn, mx] = std::minmax_element(as.begin(), as.end());
    return join_row({"0", "", "", "", "", "", "", "0", format_number(*mn), format_number(*mx), std::to_string(marginal)});
  }
  double lo = gs[*first], hi = gs[*first + 1], alo = as[*first], ahi = as[*first + 1];
  while (hi - lo > kCrossingTol) {
    const double mid = 0.5 * (lo + hi);
    const double am = a(mid);
    if ((am > 0.0) == (alo > 0.0)) {
      lo = mid;
      alo = am;
    } else {
      hi = mid;
      ahi = am;
    }
  }
  return join_row({"1", format_number(lo), format_number(hi), format_number(alo), format_number(ahi),
                   format_number(gs[*first]), format_number(gs[*first + 1]), std::to_string(changes)});
}

double cell_number(const std::string& s) {
  double x = std::numeric_limits<double>::quiet_NaN();
  to_number(s, x);
  return x;
}

std::string crossing_json(const Settings& s, const std::vector<std::string>& rows,
                          std::vector<std::string>& summary) {
  JsonWriter j;
  j.begin_object();
  j.key("family").value("isotropic drag Gamma = gamma I (kg/s), everything else as configured");
  j.key("sweep").value(s.drag.text());
  j.key("tolerance").value(kCrossingTol);
  j.key("fd_step").value(s.fd_step);
  j.key("variants").begin_array();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::vector<std::string> c = split(rows[i], ',');
    j.begin_object();
    j.key("variant").value(s.variants[i].name);
    const bool found = c.at(0) == "1";
    j.key("found").value(found);
    if (found) {
      const double lo = cell_number(c[1]), hi = cell_number(c[2]);
      j.key("crossing").value(0.5 * (lo + hi));
      const double br[2] = {lo, hi}, ab[2] = {cell_number(c[3]), cell_number(c[4])},
                   sw[2] = {cell_number(c[5]), cell_number(c[6])};
      j.key("bracket").numbers(br, 2);
      j.key("abscissa_at_bracket").numbers(ab, 2);
      j.key("sweep_bracket").numbers(sw, 2);
      j.key("direction").value(ab[0] > 0.0 ? "stabilising (unstable below, stable above)"
                                            : "destabilising (stable below, unstable above)");
      j.key("sign_changes_in_sweep").value(std::stoi(c[7]));
      summary.push_back("drag crossing " + s.variants[i].name + ": gamma = " + text_number(0.5 * (lo + hi)) +
                        " kg/s");
    } else {
      // No crossing: say what the law is over the whole sweep instead.
      const double mn = c.size() > 10 ? cell_number(c[8]) : std::nan(""),
                   mx = c.size() > 10 ? cell_number(c[9]) : std::nan("");
      const int marginal = c.size() > 10 ? std::stoi(c[10]) : 0;
      const double range[2] = {mn, mx};
      std::string what;
      if (marginal > 0)
        what = std::to_string(marginal) + " of " + std::to_string(s.drag.n) +
               " points marginal (|abscissa| <= " + format_number(kMarginalTol) +
               ": eigenvalues on the imaginary axis to finite-difference accuracy), no sign change between the others";
      else if (mx < 0.0)
        what = "stable over the whole sweep";
      else
        what = "unstable over the whole sweep";
      j.key("crossing").null();
      j.key("note").value("no crossing in the sweep: " + what);
      j.key("stable_throughout").value(marginal == 0 && mx < 0.0);
      j.key("marginal_points").value(marginal);
      j.key("abscissa_range").numbers(range, 2);
      j.key("sign_changes_in_sweep").value(0);
      summary.push_back("drag crossing " + s.variants[i].name + ": none in the sweep " + s.drag.text() + " (" + what +
                        "; spectral abscissa in [" + text_number(mn) + ", " + text_number(mx) + "])");
    }
    j.end_object();
  }
  j.end_array();
  j.end_object();
  return j.str();
}

// ---------------------------------------------------------------------------------------------
// dt
// ---------------------------------------------------------------------------------------------

const char* kDtHeader = "scheme,dt_stable,dt_unstable,criterion,deviation_stable,failure_unstable,trials,note";

/// The base of the step study: impulse durations pinned to the base step (disturbance.duration = 0
/// means one step, which would change the forcing with dt), so every trial integrates one ODE.
Config dt_base(const Config& base) {
  Config c = base;
  if (!(c.disturbance.duration > 0.0)) c.disturbance.duration = base.sim.dt;
  return c;
}

double dt_cap(const Settings& s, const Config& base) {
  return s.dt_cap > 0.0 ? s.dt_cap : std::min(2.0, base.sim.tf / 10.0);
}

struct Trial {
  bool pass = false;
  double deviation = 0.0;
  std::string why;  // failure reason
};

Trial dt_trial(const Config& base, const std::string& scheme, double dt, const Vec3& q_ref, double tol) {
  Config c = base;
  c.sim.integrator = scheme;
  c.sim.dt = dt;
  const FlightResult r = fly(c);
  Trial t;
  t.deviation = (r.q_final - q_ref).norm();
  if (r.sum.status != FlightStatus::ok)
    t.why = std::string(to_string(r.sum.status)) + " at t = " + text_number(r.sum.t_end) + " s";
  else if (!r.sum.time_to_target)
    t.why = "not settled (final distance " + text_number(r.sum.final_distance) + " m)";
  else if (!(t.deviation <= tol))
    t.why = "final position " + text_number(t.deviation) + " m from the reference";
  t.pass = t.why.empty();
  return t;
}

std::string dt_criterion(const Settings& s, const Config& base) {
  return "status ok and settled within sim.arrive_tol and |q(tf) - q_ref(tf)| <= " + format_number(s.dt_tol) +
         " m; q_ref: " + s.ref_scheme + " at dt = " + format_number(base.sim.dt / s.ref_divisor) + " s";
}

std::string dt_row(const Config& base, const Settings& s, const Vec3& q_ref, std::size_t i) {
  const std::string& scheme = s.schemes[i];
  if (!is_fixed_step(scheme, base))
    return join_row({scheme, "n/a (adaptive)", "n/a (adaptive)", "adaptive step: no step-size limit", "", "", "0", ""});
  const double dt0 = base.sim.dt, cap = dt_cap(s, base);
  int trials = 0;
  const auto trial = [&](double dt) {
    ++trials;
    return dt_trial(base, scheme, dt, q_ref, s.dt_tol);
  };
  std::optional<double> lo, hi;
  Trial tlo, thi;
  std::string note;
  const Trial t0 = trial(dt0);
  if (t0.pass) {
    lo = dt0;
    tlo = t0;
    while (*lo < cap) {
      const double next = std::min(2.0 * *lo, cap);
      const Trial t = trial(next);
      if (t.pass) {
        lo = next;
        tlo = t;
      } else {
        hi = next;
        thi = t;
        break;
      }
    }
    if (!hi) note = "no failure up to the cap " + format_number(cap) + " s";
  } else {
    hi = dt0;
    thi = t0;
    double d = dt0;
    for (int k = 0; k < 10 && !lo; ++k) {
      d *= 0.5;
      const Trial t = trial(d);
      if (t.pass) {
        lo = d;
        tlo = t;
      } else {
        hi = d;
        thi = t;
      }
    }
    if (!lo) note = "fails at every step down to sim.dt/1024";
  }
  if (lo && hi) {
    while (*hi - *lo > s.dt_rel * *lo) {
      const double mid = 0.5 * (*lo + *hi);
      const Trial t = trial(mid);
      if (t.pass) {
        lo = mid;
        tlo = t;
      } else {
        hi = mid;
        thi = t;
      }
    }
  }
  return join_row({scheme, lo ? format_number(*lo) : "", hi ? format_number(*hi) : "",
                   csv_text(dt_criterion(s, base)), lo ? csv_number(tlo.deviation) : "",
                   hi ? csv_text(thi.why) : "", std::to_string(trials), csv_text(note)});
}

// ---------------------------------------------------------------------------------------------
// gains, basin
// ---------------------------------------------------------------------------------------------

std::string flight_cells(const Summary& r) {
  return join_row({to_string(r.status), opt_number(r.time_to_target), csv_number(r.final_distance),
                   csv_number(r.peak_effort), r.realizable ? "1" : "0", csv_number(r.max_tilt_deg),
                   csv_number(r.t_end)});
}

const char* kFlightColumns = "status,time_to_target,final_distance,peak_effort,realizable,max_tilt_deg,t_end";

Config gain_point(const Config& base, const Settings& s, std::size_t i, std::size_t& v, double& xv, double& yv) {
  const auto xs = s.x.range.values(), ys = s.y.range.values();
  const std::size_t per = xs.size() * ys.size();
  v = i / per;
  xv = xs[(i % per) / ys.size()];
  yv = ys[i % ys.size()];
  Config c = with_variant(base, s.variants[v]);
  *s.x.param->number(c) = xv;
  *s.y.param->number(c) = yv;
  return c;
}

std::string gain_row(const Config& base, const Settings& s, std::size_t i) {
  std::size_t v = 0;
  double xv = 0.0, yv = 0.0;
  const Config c = gain_point(base, s, i, v, xv, yv);
  const Summary r = run_flight(c);
  const auto& var = s.variants[v];
  return join_row({var.law, tau2_frame_text(var.tau2_frame), format_number(xv), format_number(yv), flight_cells(r)});
}

Config basin_point(const Config& base, const Settings& s, std::size_t i, std::size_t& v, double& yaw,
                   double& tilt, double& omega) {
  const auto ts = s.tilt.values(), ws = s.omega.values();
  const std::size_t per_yaw = ts.size() * ws.size(), per_var = per_yaw * s.yaw.size();
  v = i / per_var;
  yaw = s.yaw[(i % per_var) / per_yaw];
  tilt = ts[(i % per_yaw) / ws.size()];
  omega = ws[i % ws.size()];
  Config c = with_variant(base, s.variants[v]);
  c.init.random = false;
  // R0 = Exp(yaw e_z) Exp(tilt e_x): tilt about the world x axis, then yaw; W0 = omega e_x (body x,
  // the tilt axis: omega > 0 increases the tilt).
  c.init.rotvec = so3::Log(so3::Exp(yaw * kDeg * Vec3::UnitZ()) * so3::Exp(tilt * kDeg * Vec3::UnitX()));
  c.init.omega = omega * Vec3::UnitX();
  return c;
}

std::string basin_row(const Config& base, const Settings& s, std::size_t i) {
  std::size_t v = 0;
  double yaw = 0.0, tilt = 0.0, omega = 0.0;
  const Config c = basin_point(base, s, i, v, yaw, tilt, omega);
  const Summary r = run_flight(c);
  const bool success = r.status == FlightStatus::ok && r.time_to_target && r.realizable;
  const auto& var = s.variants[v];
  return join_row({var.law, tau2_frame_text(var.tau2_frame), format_number(yaw), format_number(tilt),
                   format_number(omega), success ? "1" : "0", flight_cells(r)});
}

// ---------------------------------------------------------------------------------------------
// The command
// ---------------------------------------------------------------------------------------------

const char* kAbout =
    "Stability of the double-VARP closed loop. Analyses (--analyses, default hover,drag,dt), each\n"
    "writing its files into --out DIR (with config.ini and manifest.json):\n"
    "  hover  closed-loop Jacobian at the hover equilibrium (R = I, W = 0, q = q_t, v = 0) by central\n"
    "         finite differences in local coordinates delta = (dtheta, dW, dq, dv), R = Exp(dtheta),\n"
    "         for every controller variant; eigenvalues, modes, spectral abscissa: hover.json\n"
    "  drag   spectral abscissa for isotropic drag Gamma = gamma I over --drag-sweep, plus the\n"
    "         configured vehicle.drag; the zero crossing bisected to 1e-6: drag_sweep.csv,\n"
    "         drag_crossing.json\n"
    "  dt     largest stable step of every fixed-step scheme (--schemes): a step passes if the flight\n"
    "         ends with status ok, settled (time_to_target set), and its final position is within\n"
    "         --dt-tol of a reference flight (rkmk4 at sim.dt/16); from sim.dt, doubled until it fails\n"
    "         (at most --dt-cap), then bisected to a relative bracket width --dt-rel: max_dt.csv\n"
    "         (adaptive schemes: n/a). Impulses last disturbance.duration, or sim.dt of the base\n"
    "  gains  grid over two numeric parameters --x, --y, per variant: gain_map.csv\n"
    "  basin  grid of initial tilt (deg, about the world x axis) x angular speed (rad/s, about body\n"
    "         x, the tilt axis) x yaw (deg): R0 = Exp(yaw e_z) Exp(tilt e_x), W0 = omega e_x;\n"
    "         success = status ok, settled and realizable: basin.csv\n"
    "Variants (--variants): the paper's law (double-varp/world, the default with double-varp/body),\n"
    "double-varp-damped, so3-varp-full, geometric-se3, or all; each on controller.plant (the rotors\n"
    "plant with vehicle.motor_tau > 0 adds the 4 motor speeds to delta, so3-varp-full its reference\n"
    "system's 6 states). A spectral abscissa within 1e-6 of 0 counts as marginal (no crossing).\n"
    "Without --scenario and --config the base configuration is the scenario 'horizontal' (a flight\n"
    "4 m sideways), so that the flights of dt, gains and basin go somewhere.\n"
    "Results do not depend on --jobs or the MPI rank count; an interrupted run resumes.";

Settings read_settings(const cli::RunCommand& cmd, const Config& base) {
  const po::variables_map& vm = cmd.vm();
  Settings s;
  s.common = study::read_common_options(vm);
  s.analyses = parse_names("--analyses", vm["analyses"].as<std::string>(), analysis_names(), "analysis");
  // --variants: names out of controller_variants(), or "all"; unset: the default list.
  std::vector<std::string> vnames, defaults;
  for (const auto& v : controller_variants()) {
    vnames.push_back(v.name);
    if (v.by_default) defaults.push_back(v.name);
  }
  std::vector<std::string> valid = vnames;
  valid.push_back("all");
  const std::string vtext = vm["variants"].as<std::string>();
  std::vector<std::string> chosen;
  for (const auto& n : parse_names("--variants", vtext.empty() ? joined(defaults, ",") : vtext, valid, "variant"))
    for (const auto& m : n == "all" ? vnames : std::vector<std::string>{n})
      if (std::find(chosen.begin(), chosen.end(), m) == chosen.end()) chosen.push_back(m);
  for (const auto& n : chosen)
    for (const auto& v : controller_variants())
      if (v.name == n) s.variants.push_back(v);
  s.fd_step = vm["fd-step"].as<double>();
  if (!(s.fd_step > 0.0 && s.fd_step < 0.1))
    throw ConfigError("--fd-step: must be in (0, 0.1), got " + format_number(s.fd_step));
  s.drag = parse_range("--drag-sweep", vm["drag-sweep"].as<std::string>(), false, false);
  if (!(s.drag.lo >= 0.0)) throw ConfigError("--drag-sweep: drag must be non-negative, got " + s.drag.text());
  // dt
  const std::string st = vm["schemes"].as<std::string>();
  s.schemes = parse_names("--schemes", st.empty() ? joined(default_study_schemes(), ",") : st, scheme_names(), "scheme");
  s.dt_tol = vm["dt-tol"].as<double>();
  if (!(s.dt_tol > 0.0) || !std::isfinite(s.dt_tol))
    throw ConfigError("--dt-tol: must be positive, got " + format_number(s.dt_tol));
  s.dt_cap = vm["dt-cap"].as<double>();
  if (!(s.dt_cap >= 0.0) || !std::isfinite(s.dt_cap))
    throw ConfigError("--dt-cap: must be 0 (min(2 s, sim.tf/10)) or positive, got " + format_number(s.dt_cap));
  if (s.has("dt")) {
    const double cap = dt_cap(s, base);
    if (!(cap >= base.sim.dt) || cap > base.sim.tf)
      throw ConfigError("--dt-cap: the cap " + format_number(cap) + " s must lie in [sim.dt, sim.tf] = [" +
                        format_number(base.sim.dt) + ", " + format_number(base.sim.tf) + "]");
    const auto& all = scheme_names();
    if (std::find(all.begin(), all.end(), s.ref_scheme) == all.end())
      throw std::runtime_error("the reference scheme " + s.ref_scheme + " is not available");
  }
  s.dt_rel = vm["dt-rel"].as<double>();
  if (!(s.dt_rel > 0.0 && s.dt_rel <= 1.0))
    throw ConfigError("--dt-rel: must be in (0, 1], got " + format_number(s.dt_rel));
  // gains
  s.x = parse_axis("--x", vm["x"].as<std::string>(), vm["x-log"].as<bool>());
  s.y = parse_axis("--y", vm["y"].as<std::string>(), vm["y-log"].as<bool>());
  if (s.x.param == s.y.param) throw ConfigError("--y: the same parameter as --x (" + s.x.param->name + ")");
  if (s.has("gains")) {
    // Every grid value must give a valid configuration.
    const auto check = [&](const Axis& a, const char* opt) {
      for (const double val : a.range.values()) {
        Config c = base;
        *a.param->number(c) = val;
        try {
          validate(c);
        } catch (const ConfigError& e) {
          throw ConfigError(std::string(opt) + ": " + a.param->name + " = " + format_number(val) + ": " + e.what());
        }
      }
    };
    check(s.x, "--x");
    check(s.y, "--y");
  }
  // basin
  s.tilt = parse_range("--tilt", vm["tilt"].as<std::string>(), false, false);
  s.omega = parse_range("--omega", vm["omega"].as<std::string>(), false, false);
  s.yaw = parse_number_list("--yaw", vm["yaw"].as<std::string>());
  return s;
}

}  // namespace

int run_stability(const std::vector<std::string>& args) {
  return cli::guarded("stability", [&]() -> int {
    cli::RunCommand cmd("stability", "--out DIR [--analyses hover,drag,dt,gains,basin] [options]", kAbout);
    auto& o = cmd.own_options();
    o.add_options()
        ("analyses", po::value<std::string>()->default_value("hover,drag,dt")->value_name("LIST"),
         "analyses to run: hover, drag, dt, gains, basin (comma-separated)")
        ("variants", po::value<std::string>()->default_value("")->value_name("LIST"),
         "controller variants for hover, drag, gains and basin, comma-separated: double-varp/world, "
         "double-varp/body, double-varp-damped, so3-varp-full, geometric-se3, or all (default: "
         "double-varp/world,double-varp/body)")
        ("fd-step", po::value<double>()->default_value(kJacobianStep, "1e-05")->value_name("H"),
         "hover, drag: finite-difference step of the Jacobian")
        ("drag-sweep", po::value<std::string>()->default_value("0:0.2:41")->value_name("LO:HI:N"),
         "drag: isotropic drag values gamma (kg/s), N points")
        ("schemes", po::value<std::string>()->default_value("")->value_name("LIST"),
         "dt: schemes to study (default: every scheme)")
        ("dt-tol", po::value<double>()->default_value(0.05, "0.05")->value_name("M"),
         "dt: largest distance (m) of the final position from the reference flight's")
        ("dt-cap", po::value<double>()->default_value(0.0)->value_name("S"),
         "dt: largest step tried (s); 0 = min(2 s, sim.tf/10)")
        ("dt-rel", po::value<double>()->default_value(0.01)->value_name("R"),
         "dt: bisect until (dt_unstable - dt_stable) <= R dt_stable")
        ("x", po::value<std::string>()->default_value("gains.C1=1:8:8")->value_name("PARAM=LO:HI:N"),
         "gains: first grid axis, a numeric parameter; 'PARAM=log:LO:HI:N' for geometric spacing")
        ("y", po::value<std::string>()->default_value("gains.C2=0.005:0.05:10")->value_name("PARAM=LO:HI:N"),
         "gains: second grid axis")
        ("x-log", po::bool_switch()->default_value(false), "gains: geometric spacing along --x")
        ("y-log", po::bool_switch()->default_value(false), "gains: geometric spacing along --y")
        ("tilt", po::value<std::string>()->default_value("0:80:9")->value_name("LO:HI:N"),
         "basin: initial tilt about the world x axis (deg)")
        ("omega", po::value<std::string>()->default_value("0:2:9")->value_name("LO:HI:N"),
         "basin: initial angular speed about body x, the tilt axis (rad/s)")
        ("yaw", po::value<std::string>()->default_value("0")->value_name("LIST"),
         "basin: initial yaw angles (deg), comma-separated");
    study::add_common_options(o);
    if (!cmd.parse(args)) return cli::exit_ok;
    if (!cmd.vm().count("scenario") && !cmd.vm().count("config")) {
      // The default base: a flight that goes somewhere (see kAbout).
      Config c;
      apply_scenario(c, "horizontal");
      cli::apply_overrides(c, cmd.vm());
      cmd.config() = c;
    }
    const Config& base = cmd.config();
    validate(base);
    const fs::path out = cmd.require_out();
    const Settings s = read_settings(cmd, base);
    for (const auto& v : s.variants) validate(with_variant(base, v));

    // dt: the reference flight first, so that a configuration whose flight does not settle is
    // refused before anything is written.
    const Config b = dt_base(base);
    FlightResult ref;
    if (s.has("dt")) {
      Config rc = b;
      rc.sim.integrator = s.ref_scheme;
      rc.sim.dt = b.sim.dt / s.ref_divisor;
      ref = fly(rc);
      if (ref.sum.status != FlightStatus::ok || !ref.sum.time_to_target)
        throw std::runtime_error("dt: the reference flight (" + s.ref_scheme + " at dt = " + format_number(rc.sim.dt) +
                                 " s) does not settle (status " + to_string(ref.sum.status) +
                                 "): the step criterion needs a configuration whose flight settles");
    }

    // Every rank checks and creates its own temporary directory (the checks are the same on every
    // rank, so a refusal stops all of them); only rank 0 writes and commits.
    OutputDir dir(out);
    study::Evaluator ev("stability", out, settings_fingerprint(s, base), s.common.jobs, !cmd.quiet());
    std::vector<std::string> files, summary;
    const auto write = [&](const std::string& name, const std::string& text) {
      if (study::is_root()) write_file_atomic(dir.path() / name, text);
      files.push_back(name);
    };

    if (s.has("hover")) write("hover.json", hover_json(base, s, summary));

    if (s.has("drag")) {
      const std::size_t n = s.variants.size() * (static_cast<std::size_t>(s.drag.n) + 1);
      const auto rows = ev.run("drag", n, [&](std::size_t i) { return drag_row(base, s, i); });
      write("drag_sweep.csv", csv_document(kDragHeader, rows));
      const auto cross = ev.run("drag-crossing", s.variants.size(), [&](std::size_t i) { return crossing_row(base, s, i); });
      write("drag_crossing.json", crossing_json(s, cross, summary));
    }

    if (s.has("dt")) {
      const auto rows = ev.run("dt", s.schemes.size(), [&](std::size_t i) { return dt_row(b, s, ref.q_final, i); });
      write("max_dt.csv", csv_document(kDtHeader, rows));
      for (const auto& r : rows) {
        const auto c = split(r, ',');
        summary.push_back("max dt " + c[0] + ": [" + c[1] + ", " + c[2] + "]" + (c[1] == "n/a (adaptive)" ? "" : " s"));
      }
    }

    if (s.has("gains")) {
      const std::size_t n = s.variants.size() * static_cast<std::size_t>(s.x.range.n) * static_cast<std::size_t>(s.y.range.n);
      const auto rows = ev.run("gains", n, [&](std::size_t i) { return gain_row(base, s, i); });
      write("gain_map.csv", csv_document(std::string("law,tau2_frame,") + s.x.param->name + "," + s.y.param->name + "," +
                                             kFlightColumns, rows));
      std::size_t ok = 0;
      for (const auto& r : rows) ok += split(r, ',')[4] == "ok" && !split(r, ',')[5].empty();
      summary.push_back("gains: " + std::to_string(ok) + "/" + std::to_string(n) + " grid points settle");
    }

    if (s.has("basin")) {
      const std::size_t n = s.variants.size() * s.yaw.size() * static_cast<std::size_t>(s.tilt.n) *
                            static_cast<std::size_t>(s.omega.n);
      const auto rows = ev.run("basin", n, [&](std::size_t i) { return basin_row(base, s, i); });
      write("basin.csv", csv_document(std::string("law,tau2_frame,yaw_deg,tilt_deg,omega,success,") + kFlightColumns, rows));
      std::size_t ok = 0;
      for (const auto& r : rows) ok += split(r, ',')[5] == "1";
      summary.push_back("basin: " + std::to_string(ok) + "/" + std::to_string(n) + " initial conditions succeed");
    }

    files.push_back("config.ini");
    files.push_back("manifest.json");
    if (study::is_root()) {
      write_file_atomic(dir.path() / "config.ini", to_ini(base));
      const auto cf = cmd.config_file();
      write_file_atomic(dir.path() / "manifest.json",
                        manifest_json("stability", base, files, cf ? cf->string() : std::string()));
      dir.commit();
    }
    ev.finish();
    if (study::is_root() && !cmd.quiet()) {
      for (const auto& line : summary) std::cout << line << "\n";
      std::cout << "wrote " << dir.final_path().string() << "\n";
    }
    return cli::exit_ok;
  });
}

}  // namespace varp
