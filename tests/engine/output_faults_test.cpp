// Runs whose output cannot be written: a parent directory varp may not write in, a full disk (a
// file-size limit: writes fail with EFBIG once varp ignores SIGXFSZ) and SIGKILL in the middle of
// `varp reproduce`. Each must exit non-zero with a message naming the option or the file, and
// leave no half-written output: the final directories are absent, or the complete old ones, or the
// complete new ones, and the next run removes (or finishes) what a killed run left.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "run_varp.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;
using testing_support::lines;
using testing_support::read_file;
using testing_support::VarpCommandTest;

using Snapshot = std::map<std::string, std::string>;

/// Every entry under dir: relative path -> its bytes ("<dir>" for a directory, "-> target" for a
/// symlink), to compare a directory tree before and after a run byte for byte.
Snapshot snapshot(const fs::path& dir) {
  Snapshot m;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    const std::string rel = fs::relative(it->path(), dir).string();
    if (it->is_symlink())
      m[rel] = "-> " + fs::read_symlink(it->path()).string();
    else if (it->is_directory())
      m[rel] = "<dir>";
    else
      m[rel] = read_file(it->path());
  }
  return m;
}

/// The paths whose presence or content differ between two snapshots ("" if none).
std::string differences(const Snapshot& a, const Snapshot& b) {
  std::string d;
  for (const auto& [k, v] : a)
    if (!b.count(k) || b.at(k) != v) d += (b.count(k) ? "changed " : "removed ") + k + "\n";
  for (const auto& [k, v] : b)
    if (!a.count(k)) d += "added " + k + "\n";
  return d;
}

/// The pid of a process that has exited (a reaped child): what a killed run's pid looks like.
pid_t dead_pid() {
  const pid_t p = ::fork();
  if (p == 0) ::_exit(0);
  ::waitpid(p, nullptr, 0);
  return p;
}

void make_output(const fs::path& dir, const std::string& tag) {
  fs::create_directories(dir);
  std::ofstream(dir / "manifest.json") << "{}\n";
  std::ofstream(dir / "tag.txt") << tag;
}

// The reduced reproduce of the kill tests: the catalog subset and every study, shrunk (~4 s).
const std::string kReproduce =
    "reproduce --scenarios horizontal,impulse-single --quick --no-figures --out out --quiet";

class output_faults : public VarpCommandTest {
 protected:
  void TearDown() override {
    std::error_code ec;
    if (!locked_.empty()) fs::permissions(locked_, fs::perms::owner_all, fs::perm_options::add, ec);
    VarpCommandTest::TearDown();
  }

  /// Make dir_/name a directory varp cannot write in and return the prefix of the command that runs
  /// varp (root ignores permission bits: as root, varp runs as nobody through setpriv, from a copy
  /// if the build tree is not accessible to nobody). nullopt, with why, if that is impossible here.
  std::optional<std::string> unwritable(const std::string& name, std::string& why) {
    const fs::path d = dir_ / name;
    fs::create_directories(d);
    if (::geteuid() != 0) {
      fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                             fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
      locked_ = d;
      return std::string();
    }
    if (!fs::exists("/usr/bin/setpriv")) {
      why = "running as root and setpriv (util-linux) is missing: cannot drop privileges";
      return std::nullopt;
    }
    const std::string as_nobody = "/usr/bin/setpriv --reuid=65534 --regid=65534 --clear-groups";
    const auto nobody_can = [&](const std::string& test) {
      return std::system((as_nobody + " /bin/sh -c '" + test + "' 2>/dev/null").c_str()) == 0;
    };
    const auto open = fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                      fs::perms::others_read | fs::perms::others_exec;
    fs::permissions(dir_, open);
    fs::permissions(d, open);
    if (!nobody_can("test -x \"" + exe_ + "\"")) {
      fs::create_directories(dir_ / "bin");
      fs::permissions(dir_ / "bin", open);
      fs::copy_file(exe_, dir_ / "bin" / "varp", fs::copy_options::overwrite_existing);
      fs::permissions(dir_ / "bin" / "varp", open);
      exe_ = (dir_ / "bin" / "varp").string();
    }
    if (!nobody_can("test -x \"" + exe_ + "\" && cd \"" + dir_.string() + "\"") ||
        nobody_can("test -w \"" + d.string() + "\"")) {
      why = "cannot set up a directory that nobody (uid 65534) may enter but not write, with varp executable";
      return std::nullopt;
    }
    return as_nobody;
  }

  /// Prepare out/ as a complete earlier reproduce left it, beside a file it did not write
  /// (out/bench/, as scripts/bench.sh writes it).
  void prepare_results() {
    fs::create_directories(path("out/bench"));
    write("out/bench/bench.json", "{\"benchmarks\": []}\n");
    const auto r = run(kReproduce);
    ASSERT_EQ(r.code, 0) << r.err;
  }

  fs::path locked_;
};

// ------------------------------------------------------------------ a parent that is not writable

TEST_F(output_faults, SimulateUnderAnUnwritableParentFailsNamingOutAndCreatesNothing) {
  std::string why;
  const auto prefix = unwritable("locked", why);
  if (!prefix) GTEST_SKIP() << why;
  const auto r = run("simulate --scenario horizontal --out locked/sim", *prefix);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("varp simulate: --out: cannot create output directory 'locked/sim': "
                       "Permission denied"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::is_empty(path("locked")));
}

TEST_F(output_faults, MontecarloUnderAnUnwritableParentFailsNamingOutAndCreatesNothing) {
  std::string why;
  const auto prefix = unwritable("locked", why);
  if (!prefix) GTEST_SKIP() << why;
  const auto r = run("montecarlo --scenario horizontal-random --samples 5 --out locked/mc", *prefix);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("varp montecarlo: --out: cannot create 'locked/mc.partial': Permission denied"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::is_empty(path("locked")));
}

TEST_F(output_faults, ReproduceUnderAnUnwritableParentFailsNamingOutAndCreatesNothing) {
  std::string why;
  const auto prefix = unwritable("locked", why);
  if (!prefix) GTEST_SKIP() << why;
  const auto r = run("reproduce --scenarios horizontal --no-studies --no-figures --out locked/res", *prefix);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("varp reproduce: --out: cannot create output directory 'locked/res': "
                       "Permission denied"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(fs::is_empty(path("locked")));
}

// ------------------------------------------------------------------ a full disk (ulimit -f)

// `ulimit -f N` of /bin/sh counts 512-byte blocks: 8 is 4 KiB, less than one trajectory.csv or
// a study's config.ini, more than stdout.txt and stderr.txt.

TEST_F(output_faults, SimulateOnAFullDiskNamesTheFileAndLeavesNoDirectory) {
  const auto r = run("simulate --scenario horizontal --out sim", "ulimit -f 8;");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("varp simulate: cannot write '"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/trajectory.csv': File too large"), std::string::npos) << r.err;
  EXPECT_TRUE(entries_starting_with("sim").empty());  // neither sim nor sim.tmp-<pid>
}

TEST_F(output_faults, MontecarloOnAFullDiskFailsBeforeAnyFlightAndLeavesNothing) {
  // Its fingerprint (the configuration, 5 KiB) is the first file written: nothing to resume.
  const auto r = run("montecarlo --scenario horizontal-random --samples 20 --out mc --quiet", "ulimit -f 8;");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("varp montecarlo: cannot write 'mc.partial/fingerprint': File too large"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(entries_starting_with("mc").empty());
}

TEST_F(output_faults, MontecarloFilledUpMidwayLeavesNoDirectoryAndResumesOnceThereIsRoom) {
  // 9 KiB: the fingerprint fits (7.3 KiB), the log of 80 flights (180 bytes each) does not.
  const std::string study = "montecarlo --scenario horizontal-random --samples 80 --out mc";
  const auto r = run(study, "ulimit -f 18;");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("varp montecarlo: cannot write 'mc.partial/samples-r0.log': File too large"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(entries_starting_with("mc"), std::vector<std::string>{"mc.partial"});  // no mc, no mc.tmp-*
  // The flights logged before the disk filled up are not flown again.
  const auto again = run(study);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("80 flights"), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find(" 0 resumed"), std::string::npos) << again.out;
  EXPECT_EQ(lines(file("mc/samples.csv")).size(), 81u);
  EXPECT_EQ(entries_starting_with("mc"), std::vector<std::string>{"mc"});
}

TEST_F(output_faults, ReproduceOnAFullDiskNamesTheFileAndLeavesTheEarlierResultsAsTheyWere) {
  const std::string cmd = "reproduce --scenarios horizontal --no-studies --no-figures --out out --quiet";
  ASSERT_EQ(run(cmd).code, 0);
  const auto before = snapshot(path("out"));
  const auto r = run(cmd, "ulimit -f 8;");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("varp reproduce: cannot write '"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/horizontal/trajectory.csv': File too large"), std::string::npos) << r.err;
  EXPECT_EQ(differences(before, snapshot(path("out"))), "");
  EXPECT_EQ(entries_starting_with("out"), std::vector<std::string>{"out"});  // no out.tmp-<pid>
}

// ------------------------------------------------------------------ SIGKILL

TEST_F(output_faults, SimulateRemovesWhatAKilledRunLeftButNotARunningProcesssTemporaries) {
  const std::string cmd = "simulate --scenario horizontal --sim.tf=100 --out sim";
  const pid_t killed = kill_once_exists(cmd, [&](pid_t pid) {
    return path("sim.tmp-" + std::to_string(pid)) / "trajectory.csv";
  });
  ASSERT_NE(killed, 0) << "simulate finished before it could be killed";
  const std::string left = "sim.tmp-" + std::to_string(killed);
  EXPECT_EQ(entries_starting_with("sim"), std::vector<std::string>{left});
  // Not ours to remove: a running process's temporary (this test's pid), names that are not ours.
  const std::vector<std::string> foreign{"sim.tmp-" + std::to_string(::getpid()), "sim.tmp-12x", "sim.old-",
                                         "sim.tmp-0" + std::to_string(killed), "sim.backup"};
  for (const auto& f : foreign) fs::create_directories(path(f) / "inside");
  const auto r = run("simulate --scenario horizontal --out sim --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> now = entries_starting_with("sim");
  std::sort(now.begin(), now.end());
  std::vector<std::string> expected = foreign;
  expected.push_back("sim");
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(now, expected);
  for (const auto& f : foreign) EXPECT_TRUE(fs::exists(path(f) / "inside")) << f;
}

// Killed anywhere before its final renames, reproduce leaves OUT exactly as it was (the earlier
// complete run and the files it does not write); the next run removes the temporary tree.
TEST_F(output_faults, ReproduceKilledAtAnyPointLeavesTheEarlierResultsAsTheyWere) {
  prepare_results();
  const auto before = snapshot(path("out"));
  ASSERT_TRUE(before.count("montecarlo/samples.csv") && before.count("optimize-rotors/manifest.json"));
  const std::vector<std::string> points{"paper.tmp-", "paper", "montecarlo.partial", "optimize-ideal"};
  for (const auto& point : points) {
    const pid_t killed = kill_once_exists(kReproduce, [&](pid_t pid) {
      const std::string p = std::to_string(pid);
      return path("out.tmp-" + p) / (point == "paper.tmp-" ? point + p : point);
    });
    ASSERT_NE(killed, 0) << "reproduce finished before " << point << " appeared";
    EXPECT_EQ(differences(before, snapshot(path("out"))), "") << "killed once " << point << " appeared";
    // The previous killed run's tree was removed by this run; its own is left.
    EXPECT_EQ(entries_starting_with("out."), std::vector<std::string>{"out.tmp-" + std::to_string(killed)});
  }
  const auto r = run(kReproduce);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(entries_starting_with("out.").empty());
  const auto after = snapshot(path("out"));
  EXPECT_EQ(after.at("bench/bench.json"), before.at("bench/bench.json"));
  for (const auto& [k, v] : before) EXPECT_TRUE(after.count(k)) << k;
}

// A run killed during its final renames (some entries moved, others not) is finished by the next
// run: OUT ends with every entry of the killed run's tree, never a mixture, and the links the tree
// held for the report (views of OUT's other entries) are not moved.
TEST_F(output_faults, ReproduceFinishesAnUpdateKilledDuringItsRenames) {
  make_output(path("out/paper"), "old");
  make_output(path("out/montecarlo"), "new");  // already moved in by the killed run
  write("out/README.md", "old report\n");
  fs::create_directories(path("out/bench"));
  write("out/bench/bench.json", "bench\n");
  const std::string pid = std::to_string(dead_pid());
  const fs::path tree = path("out.tmp-" + pid), old = path("out.old-" + pid);
  make_output(tree / "paper", "new");
  make_output(old / "montecarlo", "old");
  std::ofstream(tree / "README.md") << "new report\n";
  fs::create_directory_symlink(fs::path("..") / "out" / "bench", tree / "bench");

  const auto r = run("reproduce --scenarios horizontal --no-studies --no-figures --out out --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(entries_starting_with("out.").empty());
  EXPECT_EQ(file("out/montecarlo/tag.txt"), "new");
  EXPECT_EQ(file("out/README.md"), "new report\n");  // not written by a --no-figures run
  EXPECT_TRUE(fs::is_directory(fs::symlink_status(path("out/bench"))));
  EXPECT_EQ(file("out/bench/bench.json"), "bench\n");
  EXPECT_TRUE(fs::exists(path("out/paper/horizontal/summary.json")));  // then this run's paper
}

// The figure scripts and the report run on the temporary tree (the report sees OUT as it will be,
// bench/ included); a failing report leaves OUT as it was, a successful run moves the report in.
TEST_F(output_faults, ReproduceDrawsFiguresAndTheReportInTheTreeBeforeMovingThemIn) {
  const std::string cmd = "reproduce --scenarios horizontal --no-studies --out out --quiet";
  fs::create_directories(path("out/bench"));
  write("out/bench/bench.json", "bench\n");
  ASSERT_EQ(run(cmd + " --no-figures").code, 0);
  fs::create_directories(path("plots"));
  write("plots/plot_flight.py",
        "import os, sys\nopen(os.path.join(sys.argv[2], 'figure.txt'), 'w').write('drawn')\n");
  const std::string report =
      "import os, sys\nout = sys.argv[1]\nnames = sorted(os.listdir(out))\n"
      "bench = open(os.path.join(out, 'bench', 'bench.json')).read()\n"
      "open(os.path.join(out, 'README.md'), 'w').write(' '.join(names) + '\\n' + bench)\n";
  const std::string plots = "VARP_PLOTS_DIR='" + path("plots").string() + "'";

  write("plots/report.py", report + "sys.exit(4)\n");
  const auto before = snapshot(path("out"));
  const auto failed = run(cmd, plots);
  EXPECT_NE(failed.code, 0);
  EXPECT_NE(failed.err.find("report.py failed (exit status 4)"), std::string::npos) << failed.err;
  EXPECT_EQ(differences(before, snapshot(path("out"))), "");
  EXPECT_EQ(entries_starting_with("out"), std::vector<std::string>{"out"});

  write("plots/report.py", report);
  const auto r = run(cmd, plots);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(file("out/paper/figure.txt"), "drawn");
  EXPECT_EQ(file("out/README.md"), "bench paper\nbench\n");
  EXPECT_TRUE(fs::is_directory(fs::symlink_status(path("out/bench"))));
  EXPECT_EQ(entries_starting_with("out"), std::vector<std::string>{"out"});
}

TEST_F(output_faults, ReproduceRefusesAFileOrAForeignDirectoryInTheWayBeforeAnyFlight) {
  write("out", "not a directory\n");
  const auto r = run("reproduce --scenarios horizontal --no-studies --no-figures --out out");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("varp reproduce: --out: 'out' exists and is not a directory"), std::string::npos)
      << r.err;
  EXPECT_EQ(file("out"), "not a directory\n");

  fs::create_directories(path("res/paper"));
  write("res/paper/notes.txt", "mine\n");
  const auto f = run("reproduce --scenarios horizontal --no-studies --no-figures --out res");
  EXPECT_EQ(f.code, 2);
  EXPECT_NE(f.err.find("'res/paper' exists and is not a varp output directory"), std::string::npos) << f.err;
  EXPECT_EQ(file("res/paper/notes.txt"), "mine\n");
  EXPECT_EQ(entries_starting_with("res"), std::vector<std::string>{"res"});
}

}  // namespace
}  // namespace varp
