// The flights of double-varp and double-varp-damped on every plant (see flight_run.hpp).
#include "varp/sim/flight_monitor.hpp"

namespace varp::detail {

Summary fly_varp(const Config& cfg, TrajectorySink* sink) { return fly_law(cfg, make_varp_law(cfg), sink); }

}  // namespace varp::detail
