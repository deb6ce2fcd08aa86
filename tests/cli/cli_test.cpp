// The `varp` command, driven as a user would (the built binary VARP_EXE in a fresh directory):
// rejected runs exit non-zero with a message naming the option and leave no output directory;
// accepted runs write the four files, and a run's config.ini reproduces it exactly.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/parameters.hpp"
#include "run_varp.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/summary_json.hpp"
#include "varp/sim/trajectory_csv.hpp"
#include "varp/studies/engine/run_record.hpp"
#include "varp/version.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;

using Result = testing_support::CommandResult;
using testing_support::read_file;

/// A fresh working directory per test; `run` executes VARP_EXE there.
class cli_command : public testing_support::VarpCommandTest {};

// ---------------------------------------------------------------------------------------------
// Rejected runs
// ---------------------------------------------------------------------------------------------

struct Rejected {
  std::string label;
  std::string args;     // after `varp simulate --sim.tf=1 --out run`
  std::string message;  // expected in stderr
  std::string also = "";
};

void PrintTo(const Rejected& r, std::ostream* os) { *os << r.args; }

class cli_rejects : public cli_command, public ::testing::WithParamInterface<Rejected> {};

TEST_P(cli_rejects, ExitsNonZeroNamingTheOptionAndLeavesNoOutputDirectory) {
  const Rejected& p = GetParam();
  write("bad.ini", "[sim]\ndt = 0.01\n\nfoo = 1\n");
  write("file", "a regular file\n");
  const Result r = run("simulate --sim.tf=1 --out run " + p.args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("varp simulate: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(p.message), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(p.also), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
  EXPECT_TRUE(entries_starting_with("run").empty()) << "leftover " << entries_starting_with("run").front();
}

INSTANTIATE_TEST_SUITE_P(
    simulate, cli_rejects,
    ::testing::Values(
        Rejected{"negative_dt", "--sim.dt=-0.01", "--sim.dt"},
        Rejected{"zero_dt", "--sim.dt=0", "--sim.dt"},
        Rejected{"nan_dt", "--sim.dt=nan", "--sim.dt", "not a finite number"},
        Rejected{"dt_not_a_number", "--sim.dt abc", "--sim.dt: expected a number, got 'abc'"},
        Rejected{"unknown_integrator", "--sim.integrator=foo", "--sim.integrator", "lie-euler"},
        Rejected{"zero_l1", "--gains.l1=0", "--gains.l1"},
        Rejected{"negative_l1", "--gains.l1=-1", "--gains.l1"},
        Rejected{"short_vector", "--init.q=1,2", "--init.q", "expected 3 comma-separated numbers"},
        Rejected{"missing_config", "--config missing.ini", "missing.ini: cannot open config file"},
        Rejected{"config_unknown_key", "--config bad.ini", "bad.ini:4: unknown key 'sim.foo'"},
        Rejected{"negative_mass", "--vehicle.mass=-1", "--vehicle.mass"},
        Rejected{"hover_outside_band", "--vehicle.w_max=300", "--vehicle.w_max", "hover speed"},
        Rejected{"unknown_scenario", "--scenario nowhere", "--scenario", "nowhere"},
        Rejected{"unknown_option", "--sim.foo=1", "--sim.foo"},
        Rejected{"abbreviated_option", "--sim.d=0.1", "--sim.d"},
        Rejected{"stray_argument", "extra", "unexpected argument 'extra'"},
        Rejected{"empty_option_name", "--=x", "unrecognised option '--=x'"},
        // A misspelt option names the nearest one (case-insensitive edit distance).
        Rejected{"misspelt_case", "--gains.c2=0.01", "unrecognised option '--gains.c2=0.01' (did you mean '--gains.C2'?)"},
        Rejected{"misspelt_letter", "--sim.integrater=rkmk4", "(did you mean '--sim.integrator'?)"},
        Rejected{"three_dashes", "---sim.dt=", "unrecognised option '---sim.dt='"},
        Rejected{"empty_config_name", "--config ''", "--config: expected a file name, got ''"}),
    [](const auto& tp) { return tp.param.label; });

TEST_F(cli_command, OutUnderARegularFileIsRejectedNamingOut) {
  write("file", "a regular file\n");
  const Result r = run("simulate --scenario above --sim.tf=1 --out file/run");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("varp simulate: --out: cannot create output directory 'file/run'"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(read_file(dir_ / "file"), "a regular file\n");
  EXPECT_TRUE(entries_starting_with("run").empty());
}

TEST_F(cli_command, MissingOutIsAUsageError) {
  const Result r = run("simulate --scenario above --sim.tf=1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("varp simulate: --out DIR is required"), std::string::npos) << r.err;
}

TEST_F(cli_command, UnknownSubcommandExitsTwoListingTheCommands) {
  const Result r = run("frobnicate --out run");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.rfind("varp: unknown command 'frobnicate' (commands: simulate, scenarios, reproduce", 0), 0u)
      << r.err;
  for (const char* c : {"converge", "stability", "montecarlo", "sweep"})
    EXPECT_NE(r.err.find(c), std::string::npos) << c;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

TEST_F(cli_command, NonVarpDirectoryIsNeverReplaced) {
  fs::create_directories(dir_ / "run");
  write("run/precious.txt", "keep me\n");
  const Result r = run("simulate --scenario above --sim.tf=1 --out run");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out: 'run' exists and is not a varp output directory"), std::string::npos)
      << r.err;
  EXPECT_EQ(read_file(dir_ / "run/precious.txt"), "keep me\n");
}

// ---------------------------------------------------------------------------------------------
// Accepted runs
// ---------------------------------------------------------------------------------------------

TEST_F(cli_command, SimulateWritesTheFourFilesWithTheSpecifiedHeaderAndStatus) {
  const Result r = run("simulate --scenario above --sim.tf=2 --out run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("ok"), std::string::npos) << r.out;
  for (const char* f : {"trajectory.csv", "summary.json", "config.ini", "manifest.json"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "run" / f)) << f;
  EXPECT_EQ(entries_starting_with("run"), std::vector<std::string>{"run"});  // no temporaries

  const std::string csv = read_file(dir_ / "run/trajectory.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header,
            "t,qx,qy,qz,vx,vy,vz,R11,R12,R13,R21,R22,R23,R31,R32,R33,wx,wy,wz,eta,dist,tilt_deg,"
            "effort,tau_x,tau_y,tau_z,rpm1,rpm2,rpm3,rpm4,target_index,target_x,target_y,target_z");
  // Every row has as many fields as the header; the last row is at t = tf.
  std::istringstream rows(csv);
  std::string line, last;
  std::getline(rows, line);
  int n = 0;
  while (std::getline(rows, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 33) << line;
    last = line;
    ++n;
  }
  EXPECT_GE(n, 2);
  EXPECT_EQ(last.substr(0, last.find(',')), "2");

  const std::string summary = read_file(dir_ / "run/summary.json");
  EXPECT_NE(summary.find("\"status\": \"ok\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"scenario\": \"above\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"integrator\": \"lie-euler\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"time_to_target\": null"), std::string::npos) << summary;  // 2 s is short
  const std::string manifest = read_file(dir_ / "run/manifest.json");
  EXPECT_NE(manifest.find("\"sim.tf\": \"2\""), std::string::npos) << manifest;
}

// A native build (-march=native) is not bit-identical to the portable one: its outputs say so,
// and a portable build's carry no "build" key, so that the golden files stay as they are.
TEST_F(cli_command, ManifestAndSummaryNameTheBuildOnlyWhenItIsNative) {
  const Result r = run("simulate --scenario above --sim.tf=0.1 --out run --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const bool native = std::string(VARP_BUILD_KIND) == "native";
  ASSERT_TRUE(native || std::string(VARP_BUILD_KIND) == "portable") << VARP_BUILD_KIND;
  for (const char* f : {"summary.json", "manifest.json"}) {
    const std::string text = read_file(dir_ / "run" / f);
    EXPECT_EQ(text.find("\"build\": \"native\"") != std::string::npos, native) << f << "\n" << text;
    EXPECT_EQ(text.find("\"build\"") != std::string::npos, native) << f << "\n" << text;
  }
}

TEST_F(cli_command, QuietPrintsNothingOnStdout) {
  const Result r = run("simulate --scenario above --sim.tf=1 --out run --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(cli_command, ConfigIniOfARunReproducesItsTrajectoryByteForByte) {
  // Values with many digits, a non-default integrator, lists and impulses.
  const Result a = run(
      "simulate --scenario impulse-double --sim.tf=12 --sim.record_every=1 --gains.C1=2.1234567890123457 "
      "--init.rotvec=0.1,-0.05,0.3 --init.omega=0.01,0.02,-0.03 --sim.integrator=euler-embedded "
      "'--target.list=1,2,3; 0.5,0.5,0.5' --target.mode=on_approach --out a");
  ASSERT_EQ(a.code, 0) << a.err;
  const Result b = run("simulate --config a/config.ini --out b");
  ASSERT_EQ(b.code, 0) << b.err;
  const std::string ta = read_file(dir_ / "a/trajectory.csv"), tb = read_file(dir_ / "b/trajectory.csv");
  EXPECT_GT(ta.size(), 1000u);
  EXPECT_TRUE(ta == tb) << "trajectories differ";
  // The effective configurations agree on every parameter.
  Config ca, cb;
  load_ini(ca, dir_ / "a/config.ini");
  load_ini(cb, dir_ / "b/config.ini");
  for (const auto& p : param_table()) EXPECT_EQ(p.get(ca), p.get(cb)) << p.name;
  EXPECT_EQ(get_param(ca, "gains.C1"), "2.1234567890123457");
}

TEST_F(cli_command, FlagOverridesTheSameKeyInAConfigFileWhichOverridesTheScenario) {
  write("my.ini", "[sim]\ntf = 3\ndt = 0.02\n[target]\nq = 1,1,1\n");
  const Result r = run("simulate --scenario above --config my.ini --sim.tf=1 --out run");
  ASSERT_EQ(r.code, 0) << r.err;
  Config c;
  load_ini(c, dir_ / "run/config.ini");
  EXPECT_EQ(get_param(c, "sim.tf"), "1");          // flag over file
  EXPECT_EQ(get_param(c, "sim.dt"), "0.02");       // file over default
  EXPECT_EQ(get_param(c, "target.q"), "1,1,1");    // file over scenario
  Config above;
  apply_scenario(above, "above");
  EXPECT_EQ(get_param(c, "gains.C1"), get_param(above, "gains.C1"));  // scenario kept elsewhere
  const std::string summary = read_file(dir_ / "run/summary.json");
  EXPECT_NE(summary.find("\"t_end\": 1,"), std::string::npos) << summary;
}

TEST_F(cli_command, ConfigFilesLayerInTheOrderGivenLaterFilesWinAndFlagsWinOverAll) {
  write("vehicle.ini", "[model]\nmass = 0.7\n[gains]\nC1 = 2\nC2 = 0.02\n");
  write("gains.ini", "[gains]\nC1 = 3\n");
  const Result r = run("simulate --scenario above --config vehicle.ini --config gains.ini --gains.C2=0.03 "
                       "--sim.tf=1 --out run --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  Config c;
  load_ini(c, dir_ / "run/config.ini");
  EXPECT_EQ(get_param(c, "model.mass"), "0.7");  // first file over the scenario and defaults
  EXPECT_EQ(get_param(c, "gains.C1"), "3");      // the later file over the earlier
  EXPECT_EQ(get_param(c, "gains.C2"), "0.03");   // the flag over both files
  EXPECT_EQ(get_param(c, "target.q"), get_param(scenario_config("above"), "target.q"));  // scenario kept
  const std::string m = read_file(dir_ / "run/manifest.json");
  EXPECT_NE(m.find("\"config_files\": [\"vehicle.ini\", \"gains.ini\"]"), std::string::npos) << m;
  // The other order: the earlier file's C1 loses to the later one.
  ASSERT_EQ(run("simulate --scenario above --config gains.ini --config vehicle.ini --sim.tf=1 --out run2 --quiet").code, 0);
  Config c2;
  load_ini(c2, dir_ / "run2/config.ini");
  EXPECT_EQ(get_param(c2, "gains.C1"), "2");
}

TEST_F(cli_command, AReplayOfARunsConfigKeepsItsScenarioName) {
  ASSERT_EQ(run("simulate --scenario below --sim.tf=2 --out a --quiet").code, 0);
  EXPECT_NE(read_file(dir_ / "a/config.ini").find("# scenario: below\n"), std::string::npos);
  ASSERT_EQ(run("simulate --config a/config.ini --out b --quiet").code, 0);
  EXPECT_NE(read_file(dir_ / "b/summary.json").find("\"scenario\": \"below\""), std::string::npos)
      << read_file(dir_ / "b/summary.json");
  EXPECT_NE(read_file(dir_ / "b/manifest.json").find("\"scenario\": \"below\""), std::string::npos);
  // A run from no scenario ("(none)": compare's and optimize's config.ini) names none, not the
  // default scenario the file's parameters have overridden.
  std::string none = read_file(dir_ / "a/config.ini");
  none.replace(none.find("# scenario: below"), 17, "# scenario: (none)");
  write("none.ini", none);
  ASSERT_EQ(run("simulate --config none.ini --out n --quiet").code, 0);
  EXPECT_NE(read_file(dir_ / "n/summary.json").find("\"scenario\": null"), std::string::npos)
      << read_file(dir_ / "n/summary.json");
  EXPECT_EQ(read_file(dir_ / "n/trajectory.csv"), read_file(dir_ / "b/trajectory.csv"));  // the same flight
  // A file without the header keeps the scenario given on the command line.
  write("gains.ini", "[gains]\nC1 = 3\n");
  ASSERT_EQ(run("simulate --scenario above --config gains.ini --sim.tf=1 --out c --quiet").code, 0);
  EXPECT_NE(read_file(dir_ / "c/summary.json").find("\"scenario\": \"above\""), std::string::npos);
}

TEST_F(cli_command, CommandsOverScenarioSetsOfferNoScenarioOptionAndPointToTheirOwn) {
  for (const char* cmd : {"compare", "optimize", "reproduce"}) {
    const Result help = run(std::string(cmd) + " --help");
    ASSERT_EQ(help.code, 0);
    EXPECT_EQ(help.out.find("--scenario NAME"), std::string::npos) << cmd;
    const Result r = run(std::string(cmd) + " --scenario above --out o");
    EXPECT_EQ(r.code, 2) << cmd;
    EXPECT_NE(r.err.find("unrecognised option '--scenario'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("did you mean '--scenarios'"), std::string::npos) << r.err;
  }
}

TEST_F(cli_command, RerunReplacesAnEarlierOutputDirectory) {
  ASSERT_EQ(run("simulate --scenario above --sim.tf=2 --out run").code, 0);
  write("run/stale.txt", "old\n");
  const Result r = run("simulate --scenario above --sim.tf=1 --out run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "run/stale.txt"));
  EXPECT_NE(read_file(dir_ / "run/manifest.json").find("\"sim.tf\": \"1\""), std::string::npos);
  EXPECT_EQ(entries_starting_with("run"), std::vector<std::string>{"run"});
}

// --out never loses another command's work: replacing its output needs --force; the same command
// replaces its own (above).
TEST_F(cli_command, AnotherCommandsOutputIsReplacedOnlyWithForce) {
  ASSERT_EQ(run("montecarlo --scenario horizontal-random --samples 2 --sim.tf=2 --out mc --quiet").code, 0);
  ASSERT_TRUE(fs::exists(dir_ / "mc/samples.csv"));
  const Result refused = run("simulate --scenario above --sim.tf=1 --out mc");
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("--out: 'mc' holds the output of 'varp montecarlo'"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--force"), std::string::npos) << refused.err;
  EXPECT_TRUE(fs::exists(dir_ / "mc/samples.csv"));  // untouched
  EXPECT_EQ(entries_starting_with("mc"), std::vector<std::string>{"mc"});
  const Result forced = run("simulate --scenario above --sim.tf=1 --out mc --force");
  ASSERT_EQ(forced.code, 0) << forced.err;
  EXPECT_FALSE(fs::exists(dir_ / "mc/samples.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "mc/trajectory.csv"));
  // The convergence study's manifest names its command as the whole line ("varp converge ...").
  ASSERT_EQ(run("converge --problem rigid-body --init.omega=1,0.5,2 --sim.tf=0.5 --schemes lie-euler --repeats 1 --out cv --quiet").code, 0);
  const Result over = run("simulate --scenario above --sim.tf=1 --out cv");
  EXPECT_NE(over.err.find("holds the output of 'varp converge'"), std::string::npos) << over.err;
}

TEST_F(cli_command, StoppedFlightWritesItsFilesAndExitsThree) {
  // 3.9 m from the target with max_dist = 1 m: diverged at t = 0.
  const Result r = run("simulate --scenario above --sim.tf=1 --sim.max_dist=1 --out run");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(r.err.rfind("varp simulate: flight stopped at t=", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  for (const char* f : {"trajectory.csv", "summary.json", "config.ini", "manifest.json"})
    EXPECT_TRUE(fs::is_regular_file(dir_ / "run" / f)) << f;
  EXPECT_NE(read_file(dir_ / "run/summary.json").find("\"status\": \"diverged\""), std::string::npos);
}

TEST_F(cli_command, TypedStudyOptionsAreReadStrictlyWithMessagesNamingThem) {
  struct Bad {
    std::string args, message;
  };
  const Bad cases[] = {
      {"montecarlo --seed -1", "--seed: expected a non-negative integer, got '-1'"},
      {"montecarlo --seed abc", "--seed: expected a non-negative integer, got 'abc'"},
      {"montecarlo --samples -3", "--samples: expected a non-negative integer, got '-3'"},
      {"montecarlo --jobs 1e3", "--jobs: expected an integer, got '1e3'"},
      {"montecarlo -j 99999999999", "--jobs: expected an integer from -2147483648 to 2147483647, got"},
      {"stability --fd-step nan", "--fd-step: 'nan' is not a finite number"},
  };
  for (const auto& c : cases) {
    const Result r = run(c.args + " --out run");
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("is invalid"), std::string::npos) << "boost's wording: " << r.err;
    EXPECT_TRUE(entries_starting_with("run").empty()) << c.args;
  }
}

TEST_F(cli_command, HelpExitsZeroAndListsCommandsAndEveryParameter) {
  Result r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* c : {"simulate", "scenarios", "reproduce"}) EXPECT_NE(r.out.find(c), std::string::npos) << c;
  r = run("simulate --help");
  EXPECT_EQ(r.code, 0) << r.err;
  for (const auto& p : param_table()) EXPECT_NE(r.out.find("--" + p.name + " "), std::string::npos) << p.name;
  EXPECT_NE(r.out.find("--out DIR"), std::string::npos);
  r = run("");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("usage: varp <command>"), std::string::npos);
}

TEST_F(cli_command, ScenariosListsTheCatalogOnePerLine) {
  const Result r = run("scenarios");
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string line;
  std::size_t n = 0;
  std::vector<Scenario> all = scenario_catalog();
  all.insert(all.end(), obstacle_catalog().begin(), obstacle_catalog().end());
  for (const auto& s : all) {
    ASSERT_TRUE(std::getline(lines, line));
    EXPECT_EQ(line.rfind(s.name + " ", 0), 0u) << line;
    EXPECT_NE(line.find(s.figure), std::string::npos) << line;
    EXPECT_NE(line.find(s.description), std::string::npos) << line;
    ++n;
  }
  EXPECT_FALSE(std::getline(lines, line)) << line;
  EXPECT_EQ(n, all.size());
  EXPECT_EQ(run("scenarios --bogus").code, 2);
}

}  // namespace
}  // namespace varp
