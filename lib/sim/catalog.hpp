// The scenario catalog: one entry per experiment of the paper's Section 3 (Figures 2-16). The
// paper's coordinates and gains were lost with its figures (docs/paper-gaps.md); the values here are the
// toolkit's own choice, documented in catalog.cpp and docs/scenarios.md.
#pragma once

#include <string>
#include <vector>

#include "varp/sim/config.hpp"

namespace varp {

struct Scenario {
  std::string name;
  std::string figure;       // the paper's figure it stands for
  std::string description;  // one line
};

/// The catalog, in the paper's order.
const std::vector<Scenario>& scenario_catalog();

/// The obstacle scenarios (docs/scenarios.md#obstacles), beyond the paper: spheres and a forbidden
/// attitude on a horizontal flight. --scenario accepts them like the catalog's; the studies that
/// fly "the catalog" (reproduce, compare, optimize: scenario_catalog, scenario_names) do not.
const std::vector<Scenario>& obstacle_catalog();

/// The names of the catalog, in its order.
std::vector<std::string> scenario_names();

/// The catalog scenario a command starts from when none is given (`varp simulate` without
/// --scenario, and every command that takes one): a flight that goes somewhere (4 m sideways), so
/// that no default run measures an origin-to-origin flight.
inline constexpr const char* kDefaultScenario = "horizontal";

/// Apply the scenario's defaults to cfg (files and flags applied afterwards override them).
/// Knows the catalog and the obstacle scenarios.
/// Throws ConfigError("<option>: unknown scenario 'x' (valid: ...)") for an unknown name, under the
/// option that named it (--scenario, or a study's --scenarios, --random-scenario, ...).
void apply_scenario(Config& cfg, const std::string& name, const std::string& option = "--scenario");

/// The default configuration with the scenario applied (apply_scenario).
Config scenario_config(const std::string& name, const std::string& option = "--scenario");

}  // namespace varp
