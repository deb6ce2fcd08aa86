// The subcommands of `varp`, one file each (cmd_<name>.cpp): each turns its flags into the typed
// options of its study, runs it through the library (varp::studies), writes its files and prints
// one summary line. Each takes the arguments after its name and returns the exit code
// (command.hpp).
#pragma once

#include <string>
#include <vector>

namespace varp::cli {

using Args = std::vector<std::string>;

int simulate_command(const Args& args);    // cmd_simulate.cpp
int scenarios_command(const Args& args);   // cmd_simulate.cpp
int reproduce_command(const Args& args);   // cmd_reproduce.cpp
int converge_command(const Args& args);    // cmd_converge.cpp
int stability_command(const Args& args);   // cmd_stability.cpp
int montecarlo_command(const Args& args);  // cmd_montecarlo.cpp
int sweep_command(const Args& args);       // cmd_sweep.cpp
int compare_command(const Args& args);     // cmd_compare.cpp
int optimize_command(const Args& args);    // cmd_optimize.cpp
int plot_command(const Args& args);        // cmd_plot.cpp
int diff_command(const Args& args);        // cmd_diff.cpp

}  // namespace varp::cli
