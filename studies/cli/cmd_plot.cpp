// `varp plot DIR [--png-out PNG_DIR]`: the figures of a varp output, drawn by the figure script
// of the command that wrote it (its manifest.json), into PNG_DIR (default DIR/figures), with the
// runner it shares with `varp reproduce` (figure_scripts.hpp).

#include <algorithm>
#include <iostream>
#include <sstream>
#include <utility>

#include "varp/sim/config.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/cli/command.hpp"
#include "varp/studies/cli/commands.hpp"
#include "varp/studies/cli/figure_scripts.hpp"
#include "varp/studies/engine/read_output.hpp"

namespace varp::cli {

namespace fs = std::filesystem;

namespace {

/// The figure script of each command's output; a single flight's directory (trajectory.csv) is
/// drawn by plot_flight.py whichever command wrote it (simulate, reproduce, compare's flights/).
const std::vector<std::pair<std::string, std::string>>& scripts_by_command() {
  static const std::vector<std::pair<std::string, std::string>> list{
      {"simulate", "plot_flight.py"},     {"converge", "plot_converge.py"},
      {"stability", "plot_stability.py"}, {"montecarlo", "plot_montecarlo.py"},
      {"sweep", "plot_sweep.py"},         {"compare", "plot_compare.py"},
      {"optimize", "plot_optimize.py"},   {"reproduce", "plot_flight.py"},
  };
  return list;
}

struct ScriptCall {
  std::string script;
  std::vector<std::string> args;
};

/// The call that draws the varp output dir, written by `owner`, into png.
ScriptCall script_for(const fs::path& dir, const std::string& owner, const fs::path& png) {
  const std::vector<std::string> out{"--png-out", png.string()};
  std::error_code ec;
  if (fs::is_regular_file(dir / "trajectory.csv", ec))
    return {"plot_flight.py", {dir.string(), out[0], out[1]}};
  if (owner == "reproduce") return {"plot_flight.py", {"--all", dir.string(), out[0], out[1]}};  // paper/
  for (const auto& [command, script] : scripts_by_command())
    if (command == owner) return {script, {dir.string(), out[0], out[1]}};
  std::vector<std::string> known;
  for (const auto& [command, script] : scripts_by_command()) known.push_back(command);
  const std::string manifest = text::quoted((dir / "manifest.json").string());
  if (owner.empty()) throw ConfigError(manifest + " names no varp command (no \"command\" entry)");
  throw ConfigError(manifest + ": written by 'varp " + owner + "', which has no figures (varp plot draws "
                    "the outputs of " + text::join(known) + ")");
}

/// The command that wrote dir ("" for none); a manifest that is not JSON is a configuration error.
std::string owner_of(const fs::path& dir) {
  try {
    return engine::read_manifest_owner(dir);
  } catch (const std::runtime_error& e) {
    throw ConfigError(std::string(e.what()) + " (not a varp manifest)");
  }
}

/// Every figure's file must exist: a script that reports one it did not write is a failure.
void check_written(const std::string& script, const fs::path& dir, const std::vector<fs::path>& wrote) {
  if (wrote.empty())
    throw std::runtime_error("the figure script " + script + " wrote no figure for " +
                             text::quoted(dir.string()));
  for (const auto& f : wrote) {
    std::error_code ec;
    if (!fs::is_regular_file(f, ec) || fs::file_size(f, ec) == 0)
      throw std::runtime_error("the figure script " + script + " reported " + text::quoted(f.string()) +
                               ", which it did not write");
  }
}

/// Draw the output dir (written by owner) into png; returns the figures written.
std::vector<fs::path> plot_output(const fs::path& dir, const std::string& owner, const fs::path& png,
                                  std::ostream* echo) {
  const ScriptCall call = script_for(dir, owner, png);
  auto wrote = run_figure_script(call.script, call.args, echo, "");
  check_written(call.script, dir, wrote);
  return wrote;
}

/// A `varp reproduce --out DIR` tree: no manifest of its own, its catalog in DIR/paper.
bool is_reproduce_tree(const fs::path& dir) {
  std::error_code ec;
  return !fs::exists(dir / "manifest.json", ec) && fs::is_directory(dir / "paper", ec) &&
         owner_of(dir / "paper") == "reproduce";
}

/// The entries of a reproduce tree that are varp outputs (paper/ and each study), by name.
std::vector<fs::path> tree_entries(const fs::path& dir) {
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::error_code ec;
    if (e.is_directory(ec) && fs::is_regular_file(e.path() / "manifest.json", ec))
      entries.push_back(e.path());
  }
  std::sort(entries.begin(), entries.end());
  return entries;
}

std::string plot_usage(const po::options_description& opts) {
  std::ostringstream os;
  os << "usage: varp plot DIR [--png-out PNG_DIR]\n\n"
        "Draw the figures of DIR, the output of a varp command (simulate, converge, stability, "
        "montecarlo,\nsweep, compare, optimize, reproduce): DIR/manifest.json names the command, "
        "and its figure script\n(studies/plots/plot_<command>.py; a flight's plot_flight.py) writes "
        "the PNGs into PNG_DIR. Prints\neach PNG written. A `varp reproduce` tree is drawn entry by "
        "entry, into PNG_DIR/<entry>/. The\nscripts run with /usr/bin/python3 (or VARP_PYTHON) and "
        "need matplotlib and numpy.\n\n"
     << opts;
  return os.str();
}

}  // namespace

int plot_command(const Args& args) {
  return guarded("plot", [&]() -> int {
    po::options_description opts("Options", 100, 50);
    opts.add_options()
        ("help,h", "print this help and exit")
        ("png-out", po::value<std::string>()->value_name("PNG_DIR"),
         "directory for the PNGs (default: DIR/figures; created if missing)")
        ("quiet,q", "print nothing on stdout");
    po::options_description all;
    all.add(opts).add_options()("dir", po::value<std::vector<std::string>>());
    po::positional_options_description positional;
    positional.add("dir", -1);
    po::variables_map vm;
    const int style = po::command_line_style::default_style & ~po::command_line_style::allow_guessing;
    po::store(po::command_line_parser(args).options(all).positional(positional).style(style).run(), vm);
    if (vm.count("help")) {
      std::cout << plot_usage(opts);
      return exit_ok;
    }
    const auto dirs = vm.count("dir") ? vm["dir"].as<std::vector<std::string>>() : std::vector<std::string>{};
    if (dirs.size() != 1)
      throw UsageError("expected one directory (varp plot DIR), got " + std::to_string(dirs.size()));
    const fs::path dir = dirs.front();
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      throw ConfigError(text::quoted(dir.string()) +
                        (fs::exists(dir, ec) ? " is not a directory" : ": no such directory"));
    const fs::path png = vm.count("png-out") ? fs::path(vm["png-out"].as<std::string>()) : dir / "figures";
    if (png.empty()) throw UsageError("--png-out: expected a directory, got ''");
    std::ostream* echo = vm.count("quiet") ? nullptr : &std::cout;

    std::vector<fs::path> wrote;
    std::string what;
    if (is_reproduce_tree(dir)) {
      for (const auto& entry : tree_entries(dir)) {
        const auto w = plot_output(entry, owner_of(entry), png / entry.filename(), echo);
        wrote.insert(wrote.end(), w.begin(), w.end());
      }
      what = "the 'varp reproduce' tree";
    } else {
      if (!fs::is_regular_file(dir / "manifest.json", ec))
        throw ConfigError(text::quoted(dir.string()) + " holds no manifest.json: it is not the output of a "
                          "varp command (varp plot takes the --out DIR of simulate, converge, ...)");
      const std::string owner = owner_of(dir);
      wrote = plot_output(dir, owner, png, echo);
      what = "the 'varp " + owner + "' output";
    }
    if (echo)
      std::cout << "plotted " << what << " " << text::quoted(dir.string()) << ": "
                << text::count(wrote.size(), "figure") << " in " << text::quoted(png.string()) << "\n";
    return exit_ok;
  });
}

}  // namespace varp::cli
