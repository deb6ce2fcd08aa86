// The parameter registry: every Config parameter under one name `section.key`, the same on the
// command line (--gains.C1=2), in an INI file ([gains] C1 = 2) and in manifests. Each entry has a
// one-line doc with units, a getter giving a canonical string (shortest round-trip form: parsing
// it gives back the same double bit for bit) and a setter that parses strictly and throws
// ConfigError naming the option (`--sim.dt: expected a number, got 'abc'`), and the row's own
// semantic check (the range of its value, e.g. `--sim.dt: must be positive and finite, got -0.1`).
// The checks that relate several parameters (dt <= tf, the rotor band around hover, ...) are
// cross_checks(); validate(cfg) runs every row's check, then every cross check.
//
// Value formats:
//   number        1.5, -2e-3 (the whole text; nan/inf rejected)
//   integer       42
//   boolean       true | false | 1 | 0
//   vec3          x,y,z
//   vec3 list     x,y,z; x,y,z; ...            (empty = none)
//   number list   t1, t2, ...                  (empty = none)
//   impulse list  t:fx,fy,fz; t:fx,fy,fz:d ... (s : N [: s]; empty = none; ":d" = own duration)
//   sphere list   x,y,z,r; x,y,z,r,Cr,lr ...   (m, m [, rad/s^2, m]; empty = none)
//   choice        one of the listed names
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/sim/laws.hpp"
#include "varp/sim/number_text.hpp"

namespace varp {

enum class ParamType {
  number, integer, boolean, vec3, vec3_list, number_list, impulse_list, sphere_list, choice, text
};

/// Short name of a value type for usage texts ("NUM", "X,Y,Z", ...).
const char* value_hint(ParamType t);

struct ParamSpec {
  std::string name;  // "section.key"
  std::string doc;   // one line, with units
  ParamType type = ParamType::number;
  std::string (*get)(const Config&) = nullptr;             // canonical, round-trippable string
  void (*set)(Config&, const std::string& value) = nullptr;  // throws ConfigError naming --name
  /// The scalar behind a ParamType::number parameter (nullptr for other types): for studies that
  /// vary one number (sweep, optimize) without going through strings.
  double* (*number)(Config&) = nullptr;
  /// The row's semantic check of its own value: throws ConfigError("--name: ...") if the value in
  /// cfg is out of range (unset model.* entries pass: they are the vehicle's). Empty for a row
  /// whose every parseable value is valid (a choice, a seed) or that is checked only against
  /// another parameter (vehicle.w_max, target.gap_max, disturbance.random_t_max: cross_checks()).
  std::function<void(const Config&)> check;
  /// The default search interval [lo, hi] of an optimiser varying this parameter (the gains of
  /// the VARP laws: a decade or more around the defaults, every bound positive, so that a search
  /// in log space is possible); empty for the parameters without one.
  std::optional<std::pair<double, double>> search_bounds;

  std::string section() const { return name.substr(0, name.find('.')); }
  std::string key() const { return name.substr(name.find('.') + 1); }
};

/// Every parameter, grouped by section in the order vehicle, model, gains, controller, init,
/// target, disturbance, wind, obstacles, attitude, sim.
const std::vector<ParamSpec>& param_table();


/// The names of param_table(), in its order ("vehicle.M", ...).
const std::vector<std::string>& param_names();

/// The entry named `name`, or nullptr.
const ParamSpec* find_param(std::string_view name);

/// Set one parameter from text. Unknown name: ConfigError("unknown parameter 'x'").
void set_param(Config& cfg, const std::string& name, const std::string& value);

/// Canonical text of one parameter. Unknown name: ConfigError("unknown parameter 'x'").
std::string get_param(const Config& cfg, const std::string& name);


/// A check of a relation between parameters (not of one value). Its message starts with "--" and
/// one of its options: `--sim.dt: must not exceed sim.tf = 1, got 2`.
struct CrossCheck {
  std::string name;                  // what it checks, in words: "sim.dt <= sim.tf"
  std::vector<std::string> options;  // the parameters it relates
  void (*check)(const Config&) = nullptr;  // throws ConfigError naming one of options
};

/// The cross-parameter checks, in the order validate runs them (after every row's check, so each
/// may assume its parameters are individually valid).
const std::vector<CrossCheck>& cross_checks();

/// Semantic checks: every row's check in table order, then every cross check; throws the first
/// ConfigError, naming the option, e.g. `--sim.dt: must be positive and finite, got -0.1`.
void validate(const Config& cfg);

/// The strict readers behind the setters, for options outside the registry (--jobs, --seed, a
/// subcommand's counts and tolerances): the whole text, blanks around it and one leading '+'
/// allowed. `name` is the option without its dashes; errors are ConfigError("--name: ..."):
/// `expected a number, got 'abc'`, `'1e999' is not a finite number`, `expected an integer from 0
/// to 10, got '11'`, `expected a non-negative integer, got '-1'`. Quoted user text in messages shows
/// control characters as \xNN.
double parse_number_text(const std::string& name, const std::string& text);
long long parse_integer_text(const std::string& name, const std::string& text, long long lo, long long hi);
std::uint64_t parse_unsigned_text(const std::string& name, const std::string& text);


}  // namespace varp
