// The flights of geometric-se3 on every plant (see flight_run.hpp).
#include "varp/sim/flight_monitor.hpp"

namespace varp::detail {

Summary fly_se3(const Config& cfg, TrajectorySink* sink) { return fly_law(cfg, make_se3_law(cfg), sink); }

}  // namespace varp::detail
