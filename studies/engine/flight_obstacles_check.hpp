// A study's flights checked before any is flown: every flight's random spheres (obstacles.random_*)
// are drawn from its own sim.seed (flight_obstacles), so a placement that fails for one flight's
// seed would stop the study midway. Each study calls this on every flight configuration up front,
// so it is refused before it writes anything.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "varp/sim/config.hpp"
#include "varp/sim/flight_obstacles.hpp"

namespace varp::engine {

/// flight_obstacles(cfg), its ConfigError naming the flight: "--obstacles.random_count: <flight>:
/// random sphere ... (flight_obstacles' hints and sim.seed = S)". `flight` as the study names it,
/// e.g. "Monte Carlo flight 7".
inline void check_flight_obstacles(const Config& cfg, const std::string& flight) {
  if (cfg.obstacles.random_count <= 0) return;
  try {
    (void)flight_obstacles(cfg);
  } catch (const ConfigError& e) {
    constexpr std::string_view option = "--obstacles.random_count: ";
    std::string_view why = e.what();
    if (why.substr(0, option.size()) == option) why.remove_prefix(option.size());
    throw ConfigError(std::string(option) + flight + ": " + std::string(why));  // why ends with the seed
  }
}

/// check_flight_obstacles on flights 0 .. n-1 of a study, config_of(i) each, named name_of(i).
template <class ConfigOf, class NameOf>
void check_flights_obstacles(std::size_t n, ConfigOf&& config_of, NameOf&& name_of) {
  for (std::size_t i = 0; i < n; ++i) check_flight_obstacles(config_of(i), name_of(i));
}

}  // namespace varp::engine
