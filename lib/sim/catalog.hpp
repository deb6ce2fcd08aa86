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

/// Apply the scenario's defaults to cfg (files and flags applied afterwards override them).
/// Throws ConfigError("--scenario: unknown scenario 'x' (valid: ...)") for an unknown name.
void apply_scenario(Config& cfg, const std::string& name);

}  // namespace varp
