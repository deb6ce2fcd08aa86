// Replay files (replay_ini.hpp).
#include "varp/sim/replay_ini.hpp"

#include <algorithm>

#include "varp/sim/catalog.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/parameters.hpp"

namespace varp {

namespace {

/// A default Config, then every catalog scenario.
std::vector<Config> probes() {
  std::vector<Config> configs{Config{}};
  for (const auto& name : scenario_names()) configs.push_back(scenario_config(name));
  return configs;
}

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

const std::vector<std::string>& scenario_parameters() {
  static const std::vector<std::string> names = [] {
    const std::vector<Config> configs = probes();
    std::vector<std::string> v;
    for (const auto& p : param_table()) {
      const std::string standard = p.get(configs.front());
      if (std::any_of(configs.begin(), configs.end(), [&](const Config& c) { return p.get(c) != standard; }))
        v.push_back(p.name);
    }
    return v;
  }();
  return names;
}

std::vector<std::string> scenario_parameters_set_by(const std::function<void(Config&)>& overrides) {
  std::vector<Config> configs = probes();
  if (overrides)
    for (auto& c : configs) overrides(c);
  std::vector<std::string> set;
  for (const auto& name : scenario_parameters()) {
    const std::string first = get_param(configs.front(), name);
    const auto same = [&](const Config& c) { return get_param(c, name) == first; };
    if (std::all_of(configs.begin(), configs.end(), same)) set.push_back(name);
  }
  return set;
}

std::string replay_ini(const Config& cfg, const std::vector<std::string>& keep, const std::string& header) {
  const auto& scenario_keys = scenario_parameters();
  return header + ini_parameters(cfg, [&](const ParamSpec& p) {
           return !contains(scenario_keys, p.name) || contains(keep, p.name);
         });
}

}  // namespace varp
