// Replay files: a configuration as INI text for `varp simulate --config FILE --scenario X`, which
// applies the defaults, then the scenario X, then FILE. Such a file must leave alone the
// parameters a scenario sets (the scenario parameters), or it would override X; it holds every
// other parameter, plus the scenario parameters its writer flew with on every scenario (set by a
// flag or a config file, or searched by an optimiser).
//
//   const auto keep = scenario_parameters_set_by([&](Config& c) { load_ini(c, "mine.ini"); });
//   write_file_atomic("replay.ini", replay_ini(effective, keep, "# what this file is\n"));
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "varp/sim/config.hpp"

namespace varp {

/// The parameters some catalog scenario sets to a value other than a default Config's (compared
/// through the registry's canonical text), in registry order. Derived from the catalog, so that a
/// scenario that sets a new parameter is covered.
const std::vector<std::string>& scenario_parameters();

/// The scenario parameters that `overrides` sets: those it leaves at one value on a default Config
/// and on every catalog scenario (where it does not set one, the scenario's values differ from
/// the default's on one of them, by the definition of a scenario parameter). Throws what
/// overrides throws.
std::vector<std::string> scenario_parameters_set_by(const std::function<void(Config&)>& overrides);

/// INI text: `header` (comment lines), then every parameter of cfg except the scenario parameters
/// that are not in `keep`, grouped by section with each key's doc as a comment. load_ini of it on a
/// scenario's configuration gives cfg's value of every parameter written, exactly.
std::string replay_ini(const Config& cfg, const std::vector<std::string>& keep, const std::string& header);

}  // namespace varp
