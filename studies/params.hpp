// The parameter registry: every Config parameter under one name `section.key`, the same on the
// command line (--gains.C1=2), in an INI file ([gains] C1 = 2) and in manifests. Each entry has a
// one-line doc with units, a getter giving a canonical string (shortest round-trip form: parsing
// it gives back the same double bit for bit) and a setter that parses strictly and throws
// ConfigError naming the option (`--sim.dt: expected a number, got 'abc'`).
//
// Value formats:
//   number        1.5, -2e-3 (the whole text; nan/inf rejected)
//   integer       42
//   boolean       true | false | 1 | 0
//   vec3          x,y,z
//   vec3 list     x,y,z; x,y,z; ...            (empty = none)
//   number list   t1, t2, ...                  (empty = none)
//   impulse list  t:fx,fy,fz; t:fx,fy,fz:d ... (s : N [: s]; empty = none; ":d" = own duration)
//   choice        one of the listed names
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "config.hpp"

namespace varp {

enum class ParamType { number, integer, boolean, vec3, vec3_list, number_list, impulse_list, choice, text };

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

  std::string section() const { return name.substr(0, name.find('.')); }
  std::string key() const { return name.substr(name.find('.') + 1); }
};

/// Every parameter, grouped by section in the order vehicle, model, gains, controller, init,
/// target, disturbance, sim.
const std::vector<ParamSpec>& param_table();

/// Names accepted by controller.law, in the order of comparisons (the paper's law first).
const std::vector<std::string>& law_names();
/// Names accepted by controller.plant.
const std::vector<std::string>& plant_names();

/// The entry named `name`, or nullptr.
const ParamSpec* find_param(std::string_view name);

/// Set one parameter from text. Unknown name: ConfigError("unknown parameter 'x'").
void set_param(Config& cfg, const std::string& name, const std::string& value);

/// Canonical text of one parameter. Unknown name: ConfigError("unknown parameter 'x'").
std::string get_param(const Config& cfg, const std::string& name);

/// Apply an INI file on top of cfg: `[section]` headers, `key = value` lines, blank lines, whole-line
/// comments starting with `#` or `;`, and trailing ` # comment`s. cfg is changed only if the whole
/// file is valid. Errors (ConfigError): `FILE: cannot open config file`,
/// `FILE:LINE: unknown key 'sim.foo'`, `FILE:LINE: <setter message>`, a key outside a section,
/// an unknown section, a duplicate key, a line that is not `key = value`.
void load_ini(Config& cfg, const std::filesystem::path& file);

/// As load_ini, from text; `source` names it in messages (FILE above).
void load_ini_text(Config& cfg, std::string_view text, const std::string& source);

/// Every parameter as INI text, grouped by section, each key preceded by its doc as a comment;
/// the scenario is written as a comment. load_ini(to_ini(c)) reproduces every parameter of c
/// exactly.
std::string to_ini(const Config& cfg);

/// Semantic checks (ranges, names, the rotor band around hover); throws ConfigError naming the
/// option, e.g. `--sim.dt: must be positive and finite, got -0.1`.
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

/// Shortest text that parses back to exactly x ("0.01", "3.13e-05", "-0"); "nan", "inf", "-inf"
/// for non-finite values.
std::string format_number(double x);

}  // namespace varp
