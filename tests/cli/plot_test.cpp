// `varp plot DIR` and the figure scripts of studies/plots, driven as a user would: on one small
// output of every command the figure script that the manifest names writes PNGs into DIR/figures
// (or --png-out), and every PNG it writes, and only those, is printed; the scripts share one
// command line (DIR [--png-out PNG_DIR], --help without inputs, exit 1 naming a missing input, 2
// on a usage error); a directory that is not a varp output, a missing interpreter or a missing
// matplotlib is refused with a message that names it.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "run_varp.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;

using Result = testing_support::CommandResult;
using testing_support::lines;
using testing_support::read_file;

const std::string kPython = "/usr/bin/python3";
const fs::path kPlots = fs::path(VARP_SOURCE_DIR) / "studies" / "plots";

/// Short runs of every command (a few flights of a few seconds each).
const std::vector<std::pair<std::string, std::string>>& small_runs() {
  static const std::vector<std::pair<std::string, std::string>> runs{
      {"simulate", "simulate --scenario horizontal --sim.tf=5"},
      {"converge", "converge --problem rigid-body --init.omega=1,0.5,2 --sim.tf=0.5 "
                   "--schemes lie-euler,rkmk4 --dts 0.02,0.01 --tols 1e-4,1e-5 --repeats 1"},
      {"stability", "stability --scenario horizontal --analyses hover,drag,dt --drag-sweep=0:0.2:5"},
      {"montecarlo", "montecarlo --scenario horizontal-random --samples=4"},
      {"sweep", "sweep --scenario horizontal --sim.tf=5 --method vector --from C1=2 --to C1=6 --steps 2"},
      {"compare", "compare --scenarios horizontal --sim.tf=5 --trajectories"},
      {"optimize", "optimize --scenarios horizontal --sim.tf=10 --budget 3 --pareto 0 --validate 0"},
      {"reproduce", "reproduce --scenarios horizontal --no-studies --sim.tf=5"},
  };
  return runs;
}

/// The figures each command's script draws for the runs above (at least these).
const std::vector<std::string>& expected_figures(const std::string& command) {
  static const std::vector<std::pair<std::string, std::vector<std::string>>> figures{
      {"simulate", {"trajectory.png", "control.png"}},
      {"converge", {"convergence.png", "work_precision.png"}},
      {"stability", {"drag.png", "hover_eigenvalues.png", "max_dt.png"}},
      {"montecarlo", {"montecarlo.png"}},
      {"sweep", {"sweep.png"}},
      {"compare", {"compare.png", "overlay_horizontal.png"}},
      {"optimize", {"history.png"}},
      {"reproduce", {"paper/horizontal/trajectory.png", "paper/horizontal/control.png"}},
  };
  for (const auto& [c, f] : figures)
    if (c == command) return f;
  static const std::vector<std::string> none;
  return none;
}

bool is_png(const fs::path& p) { return read_file(p).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

class plot : public testing_support::VarpCommandTest {
 protected:
  /// `varp COMMAND_LINE --out NAME --quiet`, expected to succeed.
  void make(const std::string& command_line, const std::string& name) const {
    const Result r = run(command_line + " --out " + name + " --quiet");
    ASSERT_EQ(r.code, 0) << command_line << "\n" << r.err;
  }
  /// Run a figure script directly (ARGS as shell words) in the working directory.
  Result script(const std::string& name, const std::string& args, const std::string& env = "") const {
    const std::string cmd = "cd '" + dir_.string() + "' && " + env + " " + kPython + " -B '" +
                            (kPlots / name).string() + "' " + args + " > script_out.txt 2> script_err.txt";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, file("script_out.txt"), file("script_err.txt")};
  }
  /// The PNG files under dir (relative to it), recursively.
  std::set<std::string> pngs_under(const fs::path& dir) const {
    std::set<std::string> s;
    if (!fs::exists(dir)) return s;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.path().extension() == ".png") s.insert(fs::relative(e.path(), dir).string());
    return s;
  }
  /// The files of the `wrote PATH` lines of stdout, relative to `base`.
  static std::set<std::string> reported(const std::string& out, const fs::path& base) {
    std::set<std::string> s;
    for (const auto& l : lines(out))
      if (l.rfind("wrote ", 0) == 0) s.insert(fs::path(l.substr(6)).lexically_relative(base).string());
    return s;
  }
};

// The user's path: any command's output, `varp plot DIR`, the figures in DIR/figures, each
// printed once, nothing else written there, nothing written beside the results.
TEST_F(plot, EveryCommandsOutputIsDrawnIntoItsFiguresDirectoryAndEveryPngIsPrinted) {
  for (const auto& [command, line] : small_runs()) {
    SCOPED_TRACE(command);
    make(line, command);
    const auto before = pngs_under(path(command));
    const Result r = run("plot " + command);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto written = pngs_under(path(command + "/figures"));
    EXPECT_EQ(reported(r.out, command + "/figures"), written) << r.out;
    for (const auto& f : expected_figures(command)) EXPECT_TRUE(written.count(f)) << f << "\n" << r.out;
    for (const auto& f : written) EXPECT_TRUE(is_png(path(command + "/figures/" + f))) << f;
    std::set<std::string> after = pngs_under(path(command));
    for (const auto& f : written) after.erase("figures/" + f);
    EXPECT_EQ(after, before) << "figures outside DIR/figures";
    const auto out = lines(r.out);
    ASSERT_FALSE(out.empty());
    const std::string n = std::to_string(written.size()) + (written.size() == 1 ? " figure" : " figures");
    EXPECT_NE(out.back().find(n), std::string::npos) << out.back();
    EXPECT_NE(out.back().find(command == "reproduce" ? "reproduce' tree" : "'varp " + command + "'"),
              std::string::npos) << out.back();
  }
}

TEST_F(plot, PngOutNamesTheDirectoryAndRerunsAreByteIdentical) {
  make("simulate --scenario horizontal --sim.tf=5", "sim");
  const Result a = run("plot sim --png-out pngs");
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(pngs_under(path("pngs")), (std::set<std::string>{"control.png", "trajectory.png"}));
  EXPECT_FALSE(fs::exists(path("sim/figures")));
  const std::string first = file("pngs/trajectory.png") + file("pngs/control.png");
  ASSERT_EQ(run("plot sim --png-out pngs --quiet").code, 0);
  EXPECT_EQ(file("pngs/trajectory.png") + file("pngs/control.png"), first);
  // No temporary file is left beside the figures.
  EXPECT_EQ(std::distance(fs::directory_iterator(path("pngs")), fs::directory_iterator()), 2);
}

// `varp reproduce` keeps its figures beside the flights and studies (where its report links
// them), by passing --png-out explicitly: the scripts' own default is DIR/figures.
TEST_F(plot, ReproduceKeepsItsFiguresBesideItsResults) {
  make("reproduce --scenarios horizontal --no-studies --sim.tf=5", "rep");
  EXPECT_EQ(pngs_under(path("rep")), (std::set<std::string>{"paper/horizontal/control.png",
                                                            "paper/horizontal/trajectory.png"}));
  EXPECT_NE(file("rep/README.md").find("paper/horizontal/trajectory.png"), std::string::npos);
  // One of its flights is drawn as a flight (its manifest names reproduce, its files a flight).
  const Result r = run("plot rep/paper/horizontal --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(pngs_under(path("rep/paper/horizontal/figures")),
            (std::set<std::string>{"control.png", "trajectory.png"}));
}

TEST_F(plot, RefusesADirectoryThatIsNotAVarpOutput) {
  fs::create_directories(path("plain"));
  write("plain/trajectory.csv", "t\n0\n");
  Result r = run("plot plain");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no manifest.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("plain/figures")));

  r = run("plot missing");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'missing': no such directory"), std::string::npos) << r.err;

  fs::create_directories(path("other"));
  write("other/manifest.json", "{\"tool\": \"varp\", \"command\": \"scenarios\"}\n");
  r = run("plot other");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'varp scenarios', which has no figures"), std::string::npos) << r.err;

  write("other/manifest.json", "{\"command\": \"simulate\",\n\"files\": [\n");
  r = run("plot other");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("other/manifest.json:3:"), std::string::npos) << r.err;

  EXPECT_EQ(run("plot").code, 2);
  r = run("plot a b");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("expected one directory"), std::string::npos) << r.err;
  EXPECT_EQ(run("plot other --png-out=").code, 2);
}

TEST_F(plot, NamesAMissingInterpreterOrMatplotlib) {
  make("simulate --scenario horizontal --sim.tf=5", "sim");
  Result r = run("plot sim", "VARP_PYTHON=/nonexistent/python3");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("'/nonexistent/python3' cannot be run"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("matplotlib"), std::string::npos) << r.err;

  // A matplotlib that cannot be imported, ahead of the real one on the module path.
  fs::create_directories(path("nompl/matplotlib"));
  write("nompl/matplotlib/__init__.py", "raise ModuleNotFoundError(\"No module named 'matplotlib'\")\n");
  r = run("plot sim", "PYTHONPATH='" + path("nompl").string() + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("No module named 'matplotlib'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("python3-matplotlib"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("plot_flight.py failed (exit status 1)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("sim/figures")));
}

// The command checks what a script reports: a figure it names but did not write, or none at all,
// is a failure, not an `ok`.
TEST_F(plot, AScriptThatReportsAFigureItDidNotWriteFails) {
  make("simulate --scenario horizontal --sim.tf=5", "sim");
  fs::create_directories(path("fake"));
  write("fake/plot_flight.py", "print('wrote sim/figures/ghost.png')\n");
  Result r = run("plot sim", "VARP_PLOTS_DIR='" + path("fake").string() + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("reported 'sim/figures/ghost.png', which it did not write"), std::string::npos)
      << r.err;
  write("fake/plot_flight.py", "pass\n");
  r = run("plot sim", "VARP_PLOTS_DIR='" + path("fake").string() + "'");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("wrote no figure"), std::string::npos) << r.err;
}

// Every figure script: DIR [--png-out PNG_DIR] (--out the same), --help without any input, a
// missing input named with exit status 1, a usage error with 2.
TEST_F(plot, EveryFigureScriptTakesTheSameArguments) {
  const std::vector<std::pair<std::string, std::string>> scripts{
      {"plot_flight.py", "trajectory.csv"}, {"plot_converge.py", "convergence.csv"},
      {"plot_stability.py", "config.ini"},  {"plot_montecarlo.py", "samples.csv"},
      {"plot_sweep.py", "summary.json"},    {"plot_compare.py", "compare.csv"},
      {"plot_optimize.py", "history.csv"},
  };
  fs::create_directories(path("empty"));
  for (const auto& [name, input] : scripts) {
    SCOPED_TRACE(name);
    Result r = script(name, "--help");
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("--png-out PNG_DIR"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("DIR/figures"), std::string::npos) << r.out;
    r = script(name, "empty --png-out pngs");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("missing input file empty/" + input), std::string::npos) << r.err;
    r = script(name, "empty --no-such-option");
    EXPECT_EQ(r.code, 2) << r.err;
  }
  EXPECT_EQ(script("plot_sweep.py", "").code, 2) << "DIR is required";
  EXPECT_FALSE(fs::exists(path("pngs")));
  EXPECT_FALSE(fs::exists(path("empty/figures")));
  EXPECT_EQ(script("report.py", "--help").code, 0);
}

// plot_optimize.py took every argument for a directory: `DIR --out PNG_DIR` looked for
// --out/history.csv, and without --out it wrote into the results directory. (geometric-se3: a law
// without a settling floor, so history.png is the only figure.)
TEST_F(plot, PlotOptimizeWritesIntoPngOutAndNotIntoTheResults) {
  make("optimize --controller.law=geometric-se3 --scenarios horizontal --sim.tf=10 --budget 3 --pareto 0 "
       "--validate 0",
       "opt");
  Result r = script("plot_optimize.py", "opt --out pngs");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(pngs_under(path("pngs")), std::set<std::string>{"history.png"});
  EXPECT_TRUE(pngs_under(path("opt")).empty());
  r = script("plot_optimize.py", "opt");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(pngs_under(path("opt")), std::set<std::string>{"figures/history.png"});
  EXPECT_EQ(r.out, "wrote opt/figures/history.png\n");
}

// The paper's law has a settling floor: plot_optimize.py draws each flight against it (floor.png).
TEST_F(plot, PlotOptimizeDrawsTheSettlingFloorOfThePapersLaw) {
  make("optimize --scenarios horizontal,vertical --sim.tf=60 --budget 3 --pareto 0 --validate 0", "opt");
  const Result r = script("plot_optimize.py", "opt --out pngs");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(pngs_under(path("pngs")), (std::set<std::string>{"floor.png", "history.png"}));
}

}  // namespace
}  // namespace varp
