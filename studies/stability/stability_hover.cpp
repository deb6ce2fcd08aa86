// The linearised analyses of the stability study (stability.hpp): hover (the Jacobian at hover of
// every variant, its spectrum and modes) and drag (the spectral abscissa over an isotropic drag
// sweep, and its zero crossing).
#include <algorithm>
#include <complex>
#include <initializer_list>
#include <stdexcept>

#include "varp/studies/stability/stability.hpp"

namespace varp::studies {

const char* to_string(HoverMode m) {
  switch (m) {
    case HoverMode::horizontal: return "horizontal";
    case HoverMode::yaw: return "yaw";
    case HoverMode::vertical: return "vertical";
  }
  return "";
}

/// delta = (dtheta, dW, dq, dv, dz, dw) (HoverLayout): dtheta, dW and dq, dv split by axis (x, y
/// horizontal; z yaw for the attitude, vertical for the position). so3-varp-full's reference
/// states (de, dW_m) split by axis like dtheta, dW; the motor speeds dw by the orthonormal rotor
/// combinations of the allocation (eq. 49): (w1 - w3)/sqrt2, (w2 - w4)/sqrt2 (pitch, roll:
/// horizontal), (-w1 + w2 - w3 + w4)/2 (yaw), (w1 + w2 + w3 + w4)/2 (collective: vertical).
HoverMode mode_of(const Eigen::VectorXcd& v, const HoverLayout& l) {
  if (v.size() != l.dim())
    throw std::invalid_argument("mode_of: an eigenvector of size " + std::to_string(v.size()) +
                                " for coordinates of " + std::to_string(l.dim()));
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
  if (horiz >= yaw && horiz >= vert) return HoverMode::horizontal;
  return yaw >= vert ? HoverMode::yaw : HoverMode::vertical;
}

// kMarginalTol: the finite-difference Jacobian has entries to ~1e-10 at h = 1e-5 (linearize.hpp);
// so3-varp-full's undamped reference error e'' = -kappa e (README "Plants and control laws") sits
// in the band on the ideal plant.
int stability_sign(double abscissa) {
  if (abscissa > kMarginalTol) return 1;
  if (abscissa < -kMarginalTol) return -1;
  return 0;
}

// ---------------------------------------------------------------------------------------------
// hover
// ---------------------------------------------------------------------------------------------

HoverResult hover_analysis(const StabilityOptions& o, const Config& base) {
  HoverResult r;
  r.equilibrium = hover_equilibrium(base);
  for (const auto& var : o.variants) {
    const Config c = with_variant(base, var);
    HoverVariant h;
    h.variant = var;
    h.plant = c.controller.plant;
    h.layout = hover_layout(c);
    h.jacobian = hover_jacobian(c, o.fd_step);
    h.spectrum = spectrum(h.jacobian, true);
    for (const auto& ev : h.spectrum.eigenvectors) h.modes.push_back(mode_of(ev, h.layout));
    h.residual = hover_residual(c);
    r.variants.push_back(std::move(h));
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// drag
// ---------------------------------------------------------------------------------------------

namespace {

Config with_drag(const Config& base, const Vec3& drag) {
  Config c = base;
  c.vehicle.drag = drag;
  return c;
}

/// Item i of the sweep: variant i / (n + 1), then the n isotropic points and the configured drag.
DragRow drag_row(const StabilityOptions& o, const Config& base, std::size_t i) {
  const std::size_t per = static_cast<std::size_t>(o.drag.n) + 1;
  const ControllerVariant& var = o.variants[i / per];
  const std::size_t k = i % per;
  DragRow r;
  r.variant = var.name;
  r.configured = k == static_cast<std::size_t>(o.drag.n);
  r.gamma = r.configured ? 0.0 : o.drag.values()[k];
  r.drag = r.configured ? base.vehicle.drag : Vec3::Constant(r.gamma);
  const Config c = with_drag(with_variant(base, var), r.drag);
  const Spectrum sp = spectrum(hover_jacobian(c, o.fd_step), true);
  r.abscissa = sp.abscissa;
  r.lead_re = sp.eigenvalues.front().real();
  r.lead_im = sp.eigenvalues.front().imag();
  r.lead_mode = mode_of(sp.eigenvectors.front(), hover_layout(c));
  return r;
}

/// The bisection of a sign change of f between lo and hi (f(lo) and f(hi) given) to width tol.
void bisect_sign_change(const std::function<double(double)>& f, double tol, DragCrossing& c) {
  while (c.hi - c.lo > tol) {
    const double mid = 0.5 * (c.lo + c.hi);
    const double am = f(mid);
    if ((am > 0.0) == (c.abscissa_lo > 0.0)) {
      c.lo = mid;
      c.abscissa_lo = am;
    } else {
      c.hi = mid;
      c.abscissa_hi = am;
    }
  }
}

}  // namespace

DragCrossing locate_crossing(const std::vector<double>& gs, const std::function<double(double)>& abscissa,
                             double tol) {
  std::vector<double> as;
  for (const double g : gs) as.push_back(abscissa(g));
  DragCrossing c;
  std::optional<std::size_t> first;
  for (std::size_t k = 0; k < gs.size(); ++k) {
    if (stability_sign(as[k]) == 0) ++c.marginal;
    if (k + 1 < gs.size() && stability_sign(as[k]) * stability_sign(as[k + 1]) < 0) {
      ++c.sign_changes;
      if (!first) first = k;
    }
  }
  if (!first) {
    const auto [mn, mx] = std::minmax_element(as.begin(), as.end());
    c.min_abscissa = *mn;
    c.max_abscissa = *mx;
    return c;
  }
  c.found = true;
  c.sweep_lo = c.lo = gs[*first];
  c.sweep_hi = c.hi = gs[*first + 1];
  c.abscissa_lo = as[*first];
  c.abscissa_hi = as[*first + 1];
  bisect_sign_change(abscissa, tol, c);
  return c;
}

DragResult drag_analysis(const StabilityOptions& o, const Config& base, engine::Context& ctx) {
  DragResult r;
  const std::size_t n = o.variants.size() * (static_cast<std::size_t>(o.drag.n) + 1);
  r.sweep = ctx.map<DragRow>("drag", n, [&](std::size_t i) { return drag_row(o, base, i); });
  r.crossings = ctx.map<DragCrossing>("drag-crossing", o.variants.size(), [&](std::size_t i) {
    const Config c = with_variant(base, o.variants[i]);
    return locate_crossing(o.drag.values(), [&](double g) {
      return spectrum(hover_jacobian(with_drag(c, Vec3::Constant(g)), o.fd_step)).abscissa;
    });
  });
  return r;
}

}  // namespace varp::studies
