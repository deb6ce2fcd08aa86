// The figure scripts of studies/plots (matplotlib, one per command's output, studies/plots/README.md):
// where they are, which one draws a varp output, and how `varp plot` and `varp reproduce` run
// them (figure_scripts.cpp).
#pragma once

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace varp::cli {

/// The directory of the scripts: studies/plots of the source tree (compiled in), or the
/// environment variable VARP_PLOTS_DIR if set (tests use it to substitute a failing script).
std::filesystem::path plots_dir();

/// The Python interpreter that runs them: /usr/bin/python3 (Debian's matplotlib and numpy,
/// scripts/setup.sh), or the environment variable VARP_PYTHON if set.
std::filesystem::path python_path();

/// Run plots_dir()/script with args (`python3 -B`: no __pycache__ beside the scripts). The
/// script's stderr passes through; each line of its stdout is written to `echo` (unless null).
/// Returns the files of its `wrote PATH` lines (the convention of every script: one line per
/// figure). Throws std::runtime_error naming the interpreter if it is missing, or the script
/// and its exit status if it fails, with `hint` appended ("" for none).
std::vector<std::filesystem::path> run_figure_script(const std::string& script,
                                                     const std::vector<std::string>& args,
                                                     std::ostream* echo, const std::string& hint);

}  // namespace varp::cli
