// The decision variables (variables.hpp).
#include "varp/studies/optimize/variables.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <tuple>

#include "varp/sim/text.hpp"
#include "varp/sim/number_text.hpp"

namespace varp::studies {

namespace {

/// A registry parameter that can be a decision variable, or ConfigError naming --params.
const ParamSpec& number_param(const std::string& name) {
  const ParamSpec* spec = find_param(name);
  if (!spec) throw ConfigError("--params: unknown parameter '" + name + "'");
  if (spec->type != ParamType::number || !spec->number)
    throw ConfigError("--params: '" + name + "' is not a number parameter (" + spec->doc +
                      "); only numbers can be optimised");
  return *spec;
}

void refuse_repeats(const std::vector<std::string>& seen, const std::string& name) {
  if (std::find(seen.begin(), seen.end(), name) != seen.end())
    throw ConfigError("--params: '" + name + "' is given twice");
}

void refuse_unknown_linear(const std::vector<std::string>& names, const std::vector<std::string>& linear) {
  for (const auto& l : linear)
    if (std::find(names.begin(), names.end(), l) == names.end())
      throw ConfigError("--linear: '" + l + "' is not one of --params");
}

/// The bounds of `range` ("LO:HI", the text after '=').
std::pair<double, double> parse_bounds(const std::string& name, const std::string& range) {
  const std::size_t colon = range.find(':');
  if (colon == std::string::npos)
    throw ConfigError("--params: " + name + ": expected bounds LO:HI after '=', got '" + range + "'");
  return {parse_option_number(range.substr(0, colon), "--params: " + name + " lower bound"),
          parse_option_number(range.substr(colon + 1), "--params: " + name + " upper bound")};
}

Variable make_variable(const VariableRequest& r, const Config& base, const std::vector<std::string>& linear) {
  Variable v;
  v.name = r.name;
  v.spec = &number_param(r.name);
  Config probe = base;
  v.start = *v.spec->number(probe);
  const auto bounds = r.bounds ? r.bounds : default_bounds(*v.spec, v.start);
  if (!bounds)
    throw ConfigError("--params: " + v.name + ": no default bounds for a start value of " + format_number(v.start) +
                      "; give them as " + v.name + "=LO:HI");
  std::tie(v.lo, v.hi) = *bounds;
  if (v.lo > v.hi)
    throw ConfigError("--params: " + v.name + ": the lower bound " + format_number(v.lo) + " exceeds the upper bound " +
                      format_number(v.hi));
  if (!(v.start >= v.lo && v.start <= v.hi))
    throw ConfigError("--params: " + v.name + ": the start value " + format_number(v.start) +
                      " (the base configuration's; set it with --" + v.name + "=...) is outside the bounds [" +
                      format_number(v.lo) + ", " + format_number(v.hi) + "]");
  v.log = v.lo > 0.0 && std::find(linear.begin(), linear.end(), v.name) == linear.end();
  return v;
}

}  // namespace

double parse_option_number(const std::string& text, const std::string& what) {
  const std::string t(text::trim(text));
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || !end || *end != '\0' || !std::isfinite(v))
    throw ConfigError(what + ": expected a number, got '" + t + "'");
  return v;
}

double Variable::from_unit(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  if (log) return std::exp(std::log(lo) + u * (std::log(hi) - std::log(lo)));
  return lo + u * (hi - lo);
}

double Variable::to_unit(double x) const {
  if (hi == lo) return 0.0;
  if (log) return (std::log(x) - std::log(lo)) / (std::log(hi) - std::log(lo));
  return (x - lo) / (hi - lo);
}

std::optional<std::pair<double, double>> default_bounds(const ParamSpec& spec, double x0) {
  if (spec.search_bounds) return spec.search_bounds;
  if (x0 > 0.0) return std::make_pair(x0 / 10.0, x0 * 10.0);
  return std::nullopt;
}

std::vector<std::string> default_params(const std::string& law) {
  if (law == "geometric-se3") return {"gains.se3_kx", "gains.se3_kv", "gains.se3_kR", "gains.se3_kW"};
  std::vector<std::string> p{"gains.C1", "gains.l1", "gains.C2", "gains.l2", "gains.Ceta", "gains.mu"};
  if (law == "double-varp-damped") p.push_back("gains.kv");
  if (law == "so3-varp-full") p.push_back("gains.kappa");
  return p;
}

std::vector<VariableRequest> parse_variable_requests(const std::string& text, const Config& base,
                                                     const std::vector<std::string>& linear) {
  std::vector<VariableRequest> requests;
  std::vector<std::string> seen;
  for (const auto& item : text::split_list(text, ',')) {
    const std::size_t eq = item.find('=');
    VariableRequest r;
    r.name = std::string(text::trim(std::string_view(item).substr(0, eq)));
    number_param(r.name);
    refuse_repeats(seen, r.name);
    seen.push_back(r.name);
    if (eq != std::string::npos) r.bounds = parse_bounds(r.name, item.substr(eq + 1));
    make_variable(r, base, linear);  // its checks, before the next item's
    requests.push_back(std::move(r));
  }
  refuse_unknown_linear(seen, linear);
  if (requests.empty()) throw ConfigError("--params: no parameter given");
  return requests;
}

std::vector<Variable> make_variables(const std::vector<VariableRequest>& requests, const Config& base,
                                     const std::vector<std::string>& linear) {
  std::vector<VariableRequest> given = requests;
  if (given.empty())
    for (const auto& name : default_params(base.controller.law)) given.push_back({name, std::nullopt});
  std::vector<Variable> vars;
  std::vector<std::string> seen;
  for (const auto& r : given) {
    refuse_repeats(seen, r.name);
    seen.push_back(r.name);
    vars.push_back(make_variable(r, base, linear));
  }
  refuse_unknown_linear(seen, linear);
  return vars;
}

std::vector<double> to_unit(const std::vector<Variable>& vars, const std::vector<double>& x) {
  std::vector<double> u;
  for (std::size_t j = 0; j < vars.size(); ++j) u.push_back(vars[j].to_unit(x[j]));
  return u;
}

std::vector<double> from_unit(const std::vector<Variable>& vars, const std::vector<double>& u) {
  std::vector<double> x;
  for (std::size_t j = 0; j < vars.size(); ++j) x.push_back(vars[j].from_unit(u[j]));
  return x;
}

std::vector<double> start_point(const std::vector<Variable>& vars) {
  std::vector<double> x;
  for (const auto& v : vars) x.push_back(v.start);
  return x;
}

}  // namespace varp::studies
