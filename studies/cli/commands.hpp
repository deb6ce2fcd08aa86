// The study subcommands of `varp` (one file each: converge.cpp, stability.cpp, montecarlo.cpp,
// sweep.cpp, compare.cpp, optimize.cpp). Each takes the arguments after its name and returns the exit code (cli.hpp).
#pragma once

#include <string>
#include <vector>

namespace varp {

int run_converge(const std::vector<std::string>& args);
int run_stability(const std::vector<std::string>& args);
int run_montecarlo(const std::vector<std::string>& args);
int run_sweep(const std::vector<std::string>& args);
int run_compare(const std::vector<std::string>& args);  // compare.cpp
int run_optimize(const std::vector<std::string>& args);  // optimize.cpp

}  // namespace varp
