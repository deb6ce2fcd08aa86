// summary.json: what one flight reports (its Summary) with the scenario, version and seed.
#pragma once

#include <string>

#include "varp/sim/config.hpp"
#include "varp/sim/summary.hpp"

namespace varp {

/// summary.json: every Summary field (status as text, empty optionals as null) plus "scenario",
/// "version", "seed" and "integrator".
std::string summary_json(const Config& cfg, const Summary& s);

}  // namespace varp
