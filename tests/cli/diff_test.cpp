// `varp diff A B` driven as a user would: between two runs it lists exactly the parameters and the
// summary entries that differ (a value spelt differently but equal is no difference), says when
// a file is missing in one, and exits like diff(1): 0 identical, 1 different, 2 trouble.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "run_varp.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;

using Result = testing_support::CommandResult;
using testing_support::lines;

constexpr const char* kFlight = "simulate --scenario horizontal --sim.tf=10 --quiet";

/// The rows of one group of diff's table: key -> the rest of the line (A's and B's values).
std::map<std::string, std::vector<std::string>> group_rows(const std::string& out, const std::string& title) {
  std::map<std::string, std::vector<std::string>> rows;
  bool in = false;
  for (const auto& l : lines(out)) {
    if (l.rfind("  ", 0) != 0) {
      in = l.rfind(title, 0) == 0;
      continue;
    }
    if (!in) continue;
    std::istringstream words(l);
    std::string key, w;
    words >> key;
    while (words >> w) rows[key].push_back(w);
  }
  return rows;
}

/// The keys of the lines that differ between two JSON files of one writer (same lines, same order):
/// what a line-by-line comparison finds, independently of diff's reader.
std::set<std::string> differing_lines(const std::string& a, const std::string& b) {
  const auto la = lines(a), lb = lines(b);
  EXPECT_EQ(la.size(), lb.size());
  std::set<std::string> keys;
  for (std::size_t i = 0; i < std::min(la.size(), lb.size()); ++i)
    if (la[i] != lb[i]) {
      const auto q = la[i].find('"');
      keys.insert(la[i].substr(q + 1, la[i].find('"', q + 1) - q - 1));
    }
  return keys;
}

/// Replace the first `from` in the file rel by `to` (the test fails if it is absent).
class diff : public testing_support::VarpCommandTest {
 protected:
  void replace_in(const std::string& rel, const std::string& from, const std::string& to) const {
    std::string t = file(rel);
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos) << rel << " lacks " << from;
    write(rel, t.replace(at, from.size(), to));
  }
  void copy_run(const std::string& from, const std::string& to) const {
    fs::copy(path(from), path(to), fs::copy_options::recursive);
  }
};

TEST_F(diff, OneGainChangedShowsThatParameterAndExactlyTheSummaryEntriesThatChanged) {
  ASSERT_EQ(run(std::string(kFlight) + " --out a").code, 0);
  ASSERT_EQ(run(std::string(kFlight) + " --gains.C1=5 --out b").code, 0);
  const Result r = run("diff a b");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(lines(r.out).at(0).substr(0, 3), "key");
  const auto config = group_rows(r.out, "configuration (config.ini)");
  EXPECT_EQ(config, (std::map<std::string, std::vector<std::string>>{{"gains.C1", {"4", "5"}}})) << r.out;

  const auto summary = group_rows(r.out, "summary (summary.json)");
  const std::string sa = file("a/summary.json"), sb = file("b/summary.json");
  const std::set<std::string> changed = differing_lines(sa, sb);
  ASSERT_FALSE(changed.empty());
  std::set<std::string> shown;
  for (const auto& [key, values] : summary) {
    shown.insert(key.substr(key.rfind('.') + 1));
    ASSERT_EQ(values.size(), 2u) << key;
    // Numbers as written in each file.
    EXPECT_NE(sa.find("\"" + key.substr(key.rfind('.') + 1) + "\": " + values[0]), std::string::npos) << key;
    EXPECT_NE(sb.find("\"" + key.substr(key.rfind('.') + 1) + "\": " + values[1]), std::string::npos) << key;
  }
  EXPECT_EQ(shown, changed) << r.out;
  EXPECT_EQ(r.out.find("run (manifest.json)"), std::string::npos) << "same command";
}

TEST_F(diff, IdenticalRunsHaveNoDifferences) {
  ASSERT_EQ(run(std::string(kFlight) + " --out a").code, 0);
  ASSERT_EQ(run(std::string(kFlight) + " --out b").code, 0);
  const Result r = run("diff a b");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "no differences between 'a' and 'b'\n");
  const Result q = run("diff a b --quiet");
  EXPECT_EQ(q.code, 0);
  EXPECT_EQ(q.out, "");
}

// Values are compared as values: config.ini through the parameter registry, summary.json's
// numbers by value.
TEST_F(diff, AValueSpeltDifferentlyButEqualIsNoDifference) {
  ASSERT_EQ(run(std::string(kFlight) + " --out a").code, 0);
  copy_run("a", "c");
  replace_in("c/config.ini", "\nC1 = 4\n", "\nC1 = 4.000e0\n");
  replace_in("c/config.ini", "\nmass = 0.65\n", "\nmass = 6.5e-1 # the same mass\n");
  replace_in("c/config.ini", "\ndrag = 0.1,0.1,0.15\n", "\ndrag = 0.10, 1e-1, 0.150\n");
  replace_in("c/summary.json", "\"t_end\": 10,", "\"t_end\": 1.0e1,");
  Result r = run("diff a c");
  EXPECT_EQ(r.code, 0) << r.out << r.err;

  replace_in("c/config.ini", "\nC1 = 4.000e0\n", "\nC1 = 4.5\n");
  replace_in("c/summary.json", "\"t_end\": 1.0e1,", "\"t_end\": 10.5,");
  r = run("diff a c");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(group_rows(r.out, "configuration"),
            (std::map<std::string, std::vector<std::string>>{{"gains.C1", {"4", "4.5"}}})) << r.out;
  EXPECT_EQ(group_rows(r.out, "summary"),
            (std::map<std::string, std::vector<std::string>>{{"t_end", {"10", "10.5"}}})) << r.out;
  EXPECT_EQ(run("diff a c -q").out, "");
  EXPECT_EQ(run("diff a c -q").code, 1);
}

TEST_F(diff, SaysWhichRunLacksAFileAndWhichCommandWroteEach) {
  ASSERT_EQ(run(std::string(kFlight) + " --out a").code, 0);
  copy_run("a", "b");
  fs::remove(path("b/summary.json"));
  Result r = run("diff a b");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.out.find("summary (summary.json): only A has summary.json (B has none)\n"), std::string::npos)
      << r.out;
  EXPECT_TRUE(group_rows(r.out, "configuration").empty()) << r.out;

  ASSERT_EQ(run("montecarlo --scenario horizontal-random --samples=2 --sim.tf=5 --quiet --out mc").code, 0);
  r = run("diff a mc");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(lines(r.out).at(1), "run (manifest.json)") << r.out;
  EXPECT_EQ(group_rows(r.out, "run (manifest.json)"),
            (std::map<std::string, std::vector<std::string>>{{"command", {"simulate", "montecarlo"}}}));
  EXPECT_EQ(group_rows(r.out, "configuration").count("init.random"), 1u) << r.out;
}

TEST_F(diff, TroubleExitsWithTwoAndNamesTheProblem) {
  ASSERT_EQ(run(std::string(kFlight) + " --out a").code, 0);
  Result r = run("diff a");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("expected two directories (varp diff A B), got 1"), std::string::npos) << r.err;
  r = run("diff a nope");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("B 'nope': no such directory"), std::string::npos) << r.err;
  fs::create_directories(path("plain"));
  r = run("diff plain a");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("A 'plain' holds neither config.ini nor summary.json"), std::string::npos) << r.err;

  copy_run("a", "c");
  replace_in("c/config.ini", "\nC1 = 4\n", "\nC1 = four\n");
  r = run("diff a c");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("c/config.ini:"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");

  copy_run("a", "d");
  write("d/summary.json", "{\n  \"status\": \"ok\",\n  \"t_end\": 10,,\n}\n");
  r = run("diff a d");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("d/summary.json:3: "), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

}  // namespace
}  // namespace varp
