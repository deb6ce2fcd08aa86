// Local sensitivities of a function at a point: the gradient and the Hessian by central finite
// differences, normalised by the value at the point, and the Hessian's symmetric
// eigen-decomposition (its flat and its stiff directions). The first part is generic (the tests
// apply it to quadratics); the second applies it to the objective of `varp optimize` at the best
// point.
//
// With steps h_j, e_j the unit vectors and f_0 = f(x0), the probes are x0, then x0 +- h_j e_j for
// each j, then x0 +- h_j e_j +- h_k e_k for each pair j < k: 1 + 2 n + 4 n (n - 1) / 2 = 2 n^2 + 1
// evaluations. From them
//   g_j  = (f(x0 + h_j e_j) - f(x0 - h_j e_j)) / (2 h_j)
//   H_jj = (f(x0 + h_j e_j) - 2 f_0 + f(x0 - h_j e_j)) / h_j^2
//   H_jk = (f(++) - f(+-) - f(-+) + f(--)) / (4 h_j h_k)
// all exact for a quadratic f up to round-off (their truncation errors involve third and fourth
// derivatives). Normalised: g / f_0 and H / f_0, the relative change of f per unit of each
// coordinate: where the coordinates are logarithms (z = ln p), g_j = d ln f / d ln p_j, so that a
// 1 % change of p_j changes f by g_j %.
//
//   const Sensitivities s = local_sensitivities(f, x0, Eigen::VectorXd::Constant(n, 1e-2));
//   s.eigenvalues(0), s.eigenvectors.col(0)   // the flattest direction (the least eigenvalue)
#pragma once

#include <Eigen/Dense>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "varp/studies/engine/context.hpp"
#include "varp/studies/optimize/objective.hpp"
#include "varp/studies/optimize/scenario_set.hpp"
#include "varp/studies/optimize/variables.hpp"

namespace varp::studies {

struct Sensitivities {
  double f0 = 0.0;                 // f(x0)
  Eigen::VectorXd gradient;        // df/dz_j, central differences
  Eigen::MatrixXd hessian;         // d2f/dz_j dz_k, symmetric
  Eigen::VectorXd gradient_rel;    // gradient / f0
  Eigen::VectorXd forward_rel;     // (f(x0 + h_j e_j) - f0) / (h_j f0): the one-sided slopes, whose
  Eigen::VectorXd backward_rel;    // (f0 - f(x0 - h_j e_j)) / (h_j f0)   mean is gradient_rel and whose
                                   // difference is h_j hessian_rel(j, j): at a kink (|x|) they
                                   // differ in sign however small the step
  Eigen::MatrixXd hessian_rel;     // hessian / f0
  Eigen::VectorXd eigenvalues;     // of hessian_rel, ascending
  Eigen::MatrixXd eigenvectors;    // column i: the unit eigenvector of eigenvalues(i), its largest
                                   // component (the first of equal magnitudes) positive
  std::size_t evaluations = 0;     // 2 n^2 + 1
};

/// 2 n^2 + 1: the evaluations of n variables' sensitivities.
std::size_t sensitivity_evaluations(std::size_t n);

/// The probe points, in the order of the header's comment (x0 first). Throws std::invalid_argument
/// for steps of another size than x0 or a step that is not positive and finite.
std::vector<Eigen::VectorXd> sensitivity_probes(const Eigen::VectorXd& x0, const Eigen::VectorXd& steps);

/// The sensitivities from the values of f at sensitivity_probes(x0, steps), in that order. Throws
/// std::invalid_argument for a count other than sensitivity_evaluations(n), a value that is not
/// finite, or f(x0) = 0 (nothing to normalise by).
Sensitivities sensitivities_from(const Eigen::VectorXd& steps, const std::vector<double>& values);

/// sensitivity_probes, f at each in order, sensitivities_from.
Sensitivities local_sensitivities(const std::function<double(const Eigen::VectorXd&)>& f,
                                  const Eigen::VectorXd& x0, const Eigen::VectorXd& steps);

// --- The objective of `varp optimize` at the best point -----------------------------------------
//
// Coordinates: the search's scales. A log-scaled variable has z = ln p (a step of 0.01 is a 1 %
// change of p); a linear one z = p / (hi - lo) (a step of 0.01 is 1 % of its range; 1 instead of
// hi - lo for equal bounds). The function is the objective J of the search's flights (the same
// flights and seeds: common random numbers), without the constraints: each probe's feasibility is
// counted, not used. Probes may leave the search box: the box is a choice of the search, not a
// physical limit, and a gradient at a bound tells whether the objective still falls beyond it.

enum class SensitivityMode { automatic, on, off };
const char* to_string(SensitivityMode m);  // "auto", "on", "off"

constexpr double kSensitivityStep = 0.03;  // h in every coordinate (docs/studies/optimize.md: why)

struct SensitivityOptions {
  SensitivityMode mode = SensitivityMode::automatic;  // --sensitivities
  double step = kSensitivityStep;                     // --sensitivity-step
};

/// "auto", "on" or "off" (trimmed), or ConfigError("--sensitivities: ...").
SensitivityMode parse_sensitivity_mode(const std::string& text);

/// Refuse a step that is not in (0, 1] (ConfigError naming --sensitivity-step).
void check_sensitivity_options(const SensitivityOptions& o);

/// Why the sensitivities of n variables are not computed under a search budget, or "" if they
/// are: always with on, never with off, with auto when 2 n^2 + 1 <= budget (they cost at most the
/// search again).
std::string sensitivities_skipped(const SensitivityOptions& o, std::size_t n, std::size_t budget);

/// v's coordinate: "ln p" or "p / range".
const char* coordinate_name(const Variable& v);

struct ObjectiveSensitivities {
  bool computed = false;
  std::string reason;  // why not, when not computed
  double step = kSensitivityStep;
  Sensitivities s;
  std::size_t infeasible_probes = 0;  // probes with a constraint violated
  std::size_t outside_box = 0;        // probes with a variable outside its bounds
};

/// The sensitivities of the objective of `flights` at physical point x (the probes' flights on
/// ctx's threads and ranks, in one map: the same numbers for any count). Not computed, with the
/// reason, where a probe outside the box is not a valid value of its parameter (a linear variable
/// at a bound of its valid range) or the objective is 0 at x.
ObjectiveSensitivities objective_sensitivities(engine::Context& ctx, const std::vector<Flight>& flights,
                                               const std::vector<Variable>& vars, const ObjectiveSpec& o,
                                               double w_min, const std::vector<double>& x, double step);

}  // namespace varp::studies
