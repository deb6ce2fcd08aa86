// Local sensitivities (sensitivity.hpp).
#include "varp/studies/optimize/sensitivity.hpp"

#include <cmath>
#include <stdexcept>

#include "varp/sim/number_text.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/text.hpp"

namespace varp::studies {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

std::size_t sensitivity_evaluations(std::size_t n) { return 2 * n * n + 1; }

namespace {

void check_steps(const VectorXd& x0, const VectorXd& steps) {
  if (steps.size() != x0.size())
    throw std::invalid_argument("sensitivities: " + std::to_string(steps.size()) + " steps for " +
                                std::to_string(x0.size()) + " variables");
  for (Index j = 0; j < steps.size(); ++j)
    if (!(steps(j) > 0.0) || !std::isfinite(steps(j)))
      throw std::invalid_argument("sensitivities: step " + std::to_string(j) + " is not positive and finite");
}

/// Where the values of the probes of one variable and of one pair start in the probe order.
std::size_t single_probe(Index j) { return 1 + 2 * static_cast<std::size_t>(j); }
std::size_t pair_probe(Index n, Index j, Index k) {
  // The pairs before (j, k) in the order (0,1), (0,2), ..., (1,2), ...: those of the rows i < j,
  // n - 1 - i each, then k - j - 1 of row j.
  const std::size_t before = static_cast<std::size_t>(j * (2 * n - j - 1) / 2 + (k - j - 1));
  return 1 + 2 * static_cast<std::size_t>(n) + 4 * before;
}

/// Each eigenvector with its largest component (the first of equal magnitudes) positive: the
/// solver's signs are arbitrary, the reports need one.
void fix_signs(MatrixXd& v) {
  for (Index c = 0; c < v.cols(); ++c) {
    Index big = 0;
    for (Index r = 1; r < v.rows(); ++r)
      if (std::fabs(v(r, c)) > std::fabs(v(big, c))) big = r;
    if (v(big, c) < 0.0) v.col(c) = -v.col(c);
  }
}

}  // namespace

std::vector<VectorXd> sensitivity_probes(const VectorXd& x0, const VectorXd& steps) {
  check_steps(x0, steps);
  const Index n = x0.size();
  std::vector<VectorXd> p{x0};
  for (Index j = 0; j < n; ++j)
    for (const double s : {1.0, -1.0}) {
      p.push_back(x0);
      p.back()(j) += s * steps(j);
    }
  for (Index j = 0; j < n; ++j)
    for (Index k = j + 1; k < n; ++k)
      for (const double sj : {1.0, -1.0})
        for (const double sk : {1.0, -1.0}) {
          p.push_back(x0);
          p.back()(j) += sj * steps(j);
          p.back()(k) += sk * steps(k);
        }
  return p;
}

Sensitivities sensitivities_from(const VectorXd& steps, const std::vector<double>& f) {
  const Index n = steps.size();
  check_steps(steps, steps);
  if (f.size() != sensitivity_evaluations(static_cast<std::size_t>(n)))
    throw std::invalid_argument("sensitivities: " + std::to_string(f.size()) + " values for " +
                                std::to_string(n) + " variables, expected 2 n^2 + 1");
  for (std::size_t i = 0; i < f.size(); ++i)
    if (!std::isfinite(f[i]))
      throw std::invalid_argument("sensitivities: the value at probe " + std::to_string(i) + " is not finite");
  if (f[0] == 0.0) throw std::invalid_argument("sensitivities: f(x0) = 0, nothing to normalise by");
  Sensitivities s;
  s.f0 = f[0];
  s.evaluations = f.size();
  s.gradient.resize(n);
  s.hessian.resize(n, n);
  s.forward_rel.resize(n);
  s.backward_rel.resize(n);
  for (Index j = 0; j < n; ++j) {
    const double plus = f[single_probe(j)], minus = f[single_probe(j) + 1], h = steps(j);
    s.gradient(j) = (plus - minus) / (2.0 * h);
    s.hessian(j, j) = (plus - 2.0 * s.f0 + minus) / (h * h);
    s.forward_rel(j) = (plus - s.f0) / (h * s.f0);
    s.backward_rel(j) = (s.f0 - minus) / (h * s.f0);
  }
  for (Index j = 0; j < n; ++j)
    for (Index k = j + 1; k < n; ++k) {
      const std::size_t q = pair_probe(n, j, k);
      s.hessian(j, k) = s.hessian(k, j) = (f[q] - f[q + 1] - f[q + 2] + f[q + 3]) / (4.0 * steps(j) * steps(k));
    }
  s.gradient_rel = s.gradient / s.f0;
  s.hessian_rel = s.hessian / s.f0;
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(s.hessian_rel);
  s.eigenvalues = eig.eigenvalues();
  s.eigenvectors = eig.eigenvectors();
  fix_signs(s.eigenvectors);
  return s;
}

Sensitivities local_sensitivities(const std::function<double(const VectorXd&)>& f, const VectorXd& x0,
                                  const VectorXd& steps) {
  std::vector<double> values;
  for (const VectorXd& x : sensitivity_probes(x0, steps)) values.push_back(f(x));
  return sensitivities_from(steps, values);
}

// --- The objective of `varp optimize` ------------------------------------------------------------

const char* to_string(SensitivityMode m) {
  switch (m) {
    case SensitivityMode::on: return "on";
    case SensitivityMode::off: return "off";
    default: return "auto";
  }
}

SensitivityMode parse_sensitivity_mode(const std::string& text) {
  const std::string t(text::trim(text));
  if (t == "auto") return SensitivityMode::automatic;
  if (t == "on") return SensitivityMode::on;
  if (t == "off") return SensitivityMode::off;
  throw ConfigError("--sensitivities: expected auto, on or off, got '" + t + "'");
}

void check_sensitivity_options(const SensitivityOptions& o) {
  if (!(o.step > 0.0 && o.step <= 1.0))
    throw ConfigError("--sensitivity-step: must be in (0, 1] (a step in ln p or in units of the range), got " +
                      format_number(o.step));
}

std::string sensitivities_skipped(const SensitivityOptions& o, std::size_t n, std::size_t budget) {
  if (o.mode == SensitivityMode::off) return "off (--sensitivities off)";
  const std::size_t cost = sensitivity_evaluations(n);
  if (o.mode == SensitivityMode::automatic && cost > budget)
    return "not computed: they cost " + std::to_string(cost) + " evaluations (2 n^2 + 1, n = " + std::to_string(n) +
           "), more than --budget " + std::to_string(budget) + " (--sensitivities on computes them)";
  return "";
}

namespace {

/// The range of a linear variable: one unit of its coordinate.
double range_of(const Variable& v) { return v.hi > v.lo ? v.hi - v.lo : 1.0; }

/// The value of v at coordinate offset d from value x: x e^d (log), x + d range (linear). At d = 0
/// it is x exactly, so that the centre probe is the best point itself.
double probe_value(const Variable& v, double x, double d) {
  return v.log ? x * std::exp(d) : x + d * range_of(v);
}

bool outside_box(const std::vector<Variable>& vars, const std::vector<double>& p) {
  for (std::size_t j = 0; j < vars.size(); ++j)
    if (p[j] < vars[j].lo || p[j] > vars[j].hi) return true;
  return false;
}

/// Why a probe outside the box cannot be flown (its configuration does not validate), or "".
std::string invalid_probe(const std::vector<Flight>& flights, const std::vector<Variable>& vars,
                          const std::vector<std::vector<double>>& points) {
  for (const auto& p : points) {
    if (!outside_box(vars, p)) continue;
    for (const Flight& f : flights) {
      Config c = f.cfg;
      for (std::size_t j = 0; j < vars.size(); ++j) vars[j].set(c, p[j]);
      try {
        validate(c);
      } catch (const ConfigError& e) {
        return std::string("not computed: a probe outside the search box is not a valid configuration (") +
               e.what() + "); a smaller --sensitivity-step may stay within the valid values";
      }
    }
  }
  return "";
}

}  // namespace

const char* coordinate_name(const Variable& v) { return v.log ? "ln p" : "p / range"; }

ObjectiveSensitivities objective_sensitivities(engine::Context& ctx, const std::vector<Flight>& flights,
                                               const std::vector<Variable>& vars, const ObjectiveSpec& o,
                                               double w_min, const std::vector<double>& x, double step) {
  ObjectiveSensitivities r;
  r.step = step;
  const auto n = static_cast<Index>(vars.size());
  const VectorXd steps = VectorXd::Constant(n, step);
  std::vector<std::vector<double>> points;
  for (const VectorXd& d : sensitivity_probes(VectorXd::Zero(n), steps)) {
    std::vector<double> p(vars.size());
    for (std::size_t j = 0; j < vars.size(); ++j) p[j] = probe_value(vars[j], x[j], d(static_cast<Index>(j)));
    points.push_back(std::move(p));
  }
  r.reason = invalid_probe(flights, vars, points);
  if (!r.reason.empty()) return r;
  const std::vector<std::vector<FlightResult>> rows = fly_points(ctx, flights, vars, points, o);
  std::vector<double> values;
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Evaluation e = aggregate(points[k], rows[k], o, w_min);
    values.push_back(e.objective);
    r.infeasible_probes += !e.feasible();
    r.outside_box += outside_box(vars, points[k]);
  }
  if (values[0] == 0.0) {
    r.reason = "not computed: the objective is 0 at the best point (nothing to normalise by)";
    return r;
  }
  // A finished search is not thrown away for its sensitivities: say why there are none.
  for (std::size_t k = 0; k < values.size(); ++k)
    if (!std::isfinite(values[k])) {
      r.reason = "not computed: the objective is not finite at probe " + std::to_string(k);
      return r;
    }
  r.s = sensitivities_from(steps, values);
  r.computed = true;
  return r;
}

}  // namespace varp::studies
