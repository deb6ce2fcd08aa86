// The decision variables of `varp optimize`: numeric registry parameters with bounds, searched in
// the unit cube u in [0, 1]^n. A variable with lo > 0 is searched on a log scale,
//   x = exp(log lo + u (log hi - log lo)),
// unless it is listed in --linear; otherwise x = lo + u (hi - lo).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/sim/parameters.hpp"

namespace varp::studies {

/// One item of --params: a parameter name, with its bounds if given (`name=LO:HI`).
struct VariableRequest {
  std::string name;
  std::optional<std::pair<double, double>> bounds;
};

struct Variable {
  std::string name;
  const ParamSpec* spec = nullptr;
  double lo = 0.0, hi = 0.0, start = 0.0;
  bool log = false;  // searched in log space (lo > 0 and not --linear)

  /// The physical value at unit coordinate u (clamped to [0, 1]).
  double from_unit(double u) const;
  /// The unit coordinate of x (0 for a variable whose bounds are equal).
  double to_unit(double x) const;
  /// Set this variable to x in cfg.
  void set(Config& cfg, double x) const { *spec->number(cfg) = x; }
};

/// The default bounds of parameter `spec` with start value x0: its registry row's search bounds
/// (ParamSpec::search_bounds: the gains of the VARP laws, docs/studies/optimize.md), [x0 / 10, 10 x0]
/// for another parameter with a positive start, none otherwise.
std::optional<std::pair<double, double>> default_bounds(const ParamSpec& spec, double x0);

/// The gains searched by default for a control law (controller.law).
std::vector<std::string> default_params(const std::string& law);

/// The number in an option's text (trimmed; finite), or ConfigError("<what>: expected a number,
/// got 'TEXT'").
double parse_option_number(const std::string& text, const std::string& what);

/// --params "a,b=lo:hi,..." as requests, each checked as make_variables checks it (against the
/// start values of `base` and the --linear names), item by item, so that the first error reported
/// is the one of the earliest item. Throws ConfigError("--params: ...") for an unknown, non-number
/// or repeated parameter, bounds that are not `LO:HI` numbers, no default bounds, LO > HI or a
/// start outside the bounds, then ConfigError("--linear: ...") for a name that is not one of them,
/// then ConfigError("--params: no parameter given") for an empty list.
std::vector<VariableRequest> parse_variable_requests(const std::string& text, const Config& base,
                                                     const std::vector<std::string>& linear);

/// The variables of the requests, with the start values of `base` and the --linear names (empty
/// requests: default_params(base.controller.law) with their default bounds). Throws ConfigError
/// naming --params (unknown, non-number or repeated parameter, no default bounds, LO > HI, a start
/// outside the bounds, nothing given) or --linear (a name that is not a variable).
std::vector<Variable> make_variables(const std::vector<VariableRequest>& requests, const Config& base,
                                     const std::vector<std::string>& linear);

/// The unit point of physical point x, and back.
std::vector<double> to_unit(const std::vector<Variable>& vars, const std::vector<double>& x);
std::vector<double> from_unit(const std::vector<Variable>& vars, const std::vector<double>& u);
/// The start values of the variables.
std::vector<double> start_point(const std::vector<Variable>& vars);

}  // namespace varp::studies
