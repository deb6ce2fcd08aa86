// The obstacle outputs through the command: `varp stability --analyses traps` writes traps.csv and
// traps_yaw.csv byte-identical for --jobs 1 and 2, and the figure scripts draw them (traps.png) and
// the flights among obstacles (trajectory.png, control.png), reading the spheres from the run's
// config.ini: a malformed sphere list there is refused naming it.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "run_varp.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;
using testing_support::read_file;

bool starts_as_png(const fs::path& p) { return read_file(p).rfind("\x89PNG\r\n\x1a\n", 0) == 0; }

class obstacle_outputs : public testing_support::VarpCommandTest {};

// A 3 x 3 grid and 2 yaws of 20 s flights (under a second of flying).
const char* kTrapArgs = "stability --scenario obstacle-trap --analyses traps --trap-grid 3 --trap-yaws 2 --sim.tf 20";

TEST_F(obstacle_outputs, TrapMapIsByteIdenticalForOneAndTwoJobsAndIsDrawn) {
  const auto r1 = run(std::string(kTrapArgs) + " --jobs 1 --out j1");
  ASSERT_EQ(r1.code, 0) << r1.err;
  const auto r2 = run(std::string(kTrapArgs) + " --jobs 2 --out j2 --quiet");
  ASSERT_EQ(r2.code, 0) << r2.err;
  for (const char* f : {"traps.csv", "traps_yaw.csv", "config.ini"})
    EXPECT_EQ(read_file(path("j1") / f), read_file(path("j2") / f)) << f;
  // 9 starts and 2 yaws, each row with its outcome; the summary counts them.
  const std::string grid = read_file(path("j1/traps.csv"));
  EXPECT_EQ(std::count(grid.begin(), grid.end(), '\n'), 10);
  EXPECT_NE(r1.out.find("traps start grid: "), std::string::npos) << r1.out;
  EXPECT_NE(r1.out.find(" of 9"), std::string::npos) << r1.out;
  const auto p = run("plot j1 --quiet");
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_TRUE(starts_as_png(path("j1/figures/traps.png")));
}

TEST_F(obstacle_outputs, FlightFiguresReadTheSpheresFromConfigIni) {
  ASSERT_EQ(run("simulate --scenario obstacle-between --sim.tf 8 --out sim --quiet").code, 0);
  ASSERT_EQ(run("plot sim --quiet").code, 0);
  EXPECT_TRUE(starts_as_png(path("sim/figures/trajectory.png")));
  EXPECT_TRUE(starts_as_png(path("sim/figures/control.png")));
  // A sphere of 3 numbers in the run's config.ini: refused, naming the entry.
  std::string ini = read_file(path("sim/config.ini"));
  const auto at = ini.find("spheres = ");
  ASSERT_NE(at, std::string::npos);
  ini.replace(at, ini.find('\n', at) - at, "spheres = 1,2,3");
  std::ofstream(path("sim/config.ini")) << ini;
  const auto bad = run("plot sim");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("[obstacles] spheres"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("needs 4 or 6 numbers"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace varp
