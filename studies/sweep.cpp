#include <stdexcept>

#include "studies.hpp"

namespace varp {

int run_sweep(const std::vector<std::string>&) { throw std::runtime_error("not implemented yet"); }

}  // namespace varp
