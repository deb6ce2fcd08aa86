// `varp reproduce`: implemented in reproduce.cpp.
#pragma once

#include <string>
#include <vector>

namespace varp {

/// `varp reproduce [options]` (the arguments after the subcommand name); returns the exit code.
int run_reproduce(const std::vector<std::string>& args);

}  // namespace varp
