// The flights of so3-varp-full on every plant (see flight_run.hpp).
#include "varp/sim/flight_monitor.hpp"

namespace varp::detail {

Summary fly_so3_full(const Config& cfg, TrajectorySink* sink) { return fly_law(cfg, make_so3_full_law(cfg), sink); }

}  // namespace varp::detail
