// INI files of parameters: `[section]` then `key = value`, the same names as the command line's
// --section.key. A run's config.ini (to_ini) is accepted unchanged by --config.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "varp/sim/config.hpp"
#include "varp/sim/parameters.hpp"

namespace varp {

/// Apply an INI file on top of cfg: `[section]` headers, `key = value` lines, blank lines, whole-line
/// comments starting with `#` or `;`, and trailing ` # comment`s. cfg is changed only if the whole
/// file is valid. Errors (ConfigError): `FILE: cannot open config file`,
/// `FILE:LINE: unknown key 'sim.foo'`, `FILE:LINE: <setter message>`, a key outside a section,
/// an unknown section, a duplicate key, a line that is not `key = value`. The header comment
/// `# scenario: NAME` that to_ini writes (before any section) sets cfg.scenario to NAME if it is a
/// catalog scenario, else ("(none)") to "", and nothing else: a replay of a run's config.ini keeps
/// its scenario's name, and a file without the header keeps the name of the layers before it.
void load_ini(Config& cfg, const std::filesystem::path& file);

/// As load_ini, from text; `source` names it in messages (FILE above).
void load_ini_text(Config& cfg, std::string_view text, const std::string& source);

/// Every parameter as INI text, grouped by section, each key preceded by its doc as a comment;
/// the scenario is written as the comment `# scenario: NAME`. load_ini(to_ini(c)) reproduces every
/// parameter of c exactly, and its scenario name.
std::string to_ini(const Config& cfg);

/// The parameters of cfg for which include(p) holds, as to_ini writes them (grouped by section,
/// each key preceded by its doc as a comment), without to_ini's header.
std::string ini_parameters(const Config& cfg, const std::function<bool(const ParamSpec&)>& include);

}  // namespace varp
