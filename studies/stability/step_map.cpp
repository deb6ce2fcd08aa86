// The linearised one-step map of a fixed-step scheme and the step where its spectral radius
// crosses 1 (step_map.hpp).
#include "varp/studies/stability/step_map.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <memory>

#include "varp/sim/number_text.hpp"

namespace varp::studies {

LocalStep system_step(const System& sys, const std::string& scheme, const DynamicState& eq) {
  return [&sys, scheme, eq](const Eigen::VectorXd& delta, double h) {
    DynamicState s = retract(eq, delta);
    IntegratorOptions o;
    o.dt = h;
    sys.integrate(scheme, o, s, 0.0, h, [](void*, double, const Mat3&, const double*, int) { return true; },
                  nullptr);
    return local_coordinates(eq, s);
  };
}

Eigen::MatrixXd step_jacobian(const LocalStep& phi, int n, double h, double eps) {
  Eigen::MatrixXd M(n, n);
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n; ++j) {
    d[j] = eps;
    const Eigen::VectorXd fp = phi(d, h);
    d[j] = -eps;
    const Eigen::VectorXd fm = phi(d, h);
    d[j] = 0.0;
    M.col(j) = (fp - fm) / (2.0 * eps);
  }
  return M;
}

double spectral_radius(const Eigen::MatrixXd& M) {
  // A step that overflowed has no spectrum: it is as unstable as it gets.
  if (!M.allFinite()) return std::numeric_limits<double>::infinity();
  double r = 0.0;
  for (const std::complex<double>& l : spectrum(M).eigenvalues) r = std::max(r, std::abs(l));
  return r;
}

StepPrediction predict_max_dt(const StepSearch& s, const std::function<double(double)>& rho) {
  const StepBracket b = bracket_max_dt(s, [&](double h) {
    StepTrial t;
    t.deviation = rho(h);
    t.pass = t.deviation < 1.0;  // a NaN radius (a step that overflows) fails
    return t;
  });
  StepPrediction p;
  p.stable = b.stable;
  p.unstable = b.unstable;
  if (b.stable) p.rho_stable = b.at_stable.deviation;
  if (!b.unstable)
    p.note = "spectral radius < 1 up to the cap " + format_number(s.cap) + " s: no linear limit in that range";
  if (!b.stable)
    p.note = "spectral radius >= 1 (" + text_number(b.at_unstable.deviation) + ") down to dt = " +
             format_number(*b.unstable) +
             " s: the linearisation at hover is unstable or every step tried is too large";
  return p;
}

StepPrediction predict_hover_max_dt(const Config& cfg, const std::string& scheme, const StepSearch& s) {
  const Config c = hover_config(cfg);
  const std::unique_ptr<System> sys = make_system(c);
  const DynamicState eq = sys->hover_state(c.target.q);
  const LocalStep phi = system_step(*sys, scheme, eq);
  const int n = 3 + sys->dim();
  return predict_max_dt(s, [&](double h) { return spectral_radius(step_jacobian(phi, n, h)); });
}

}  // namespace varp::studies
