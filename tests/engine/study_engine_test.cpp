// The study engine (studies/study.hpp) used directly: rows come back in index order and do not
// depend on the thread count; an interrupted evaluation keeps its finished rows and a rerun
// evaluates only the missing ones, giving the rows of an uninterrupted run; another configuration
// is refused; a truncated log line (an interrupted write) is recomputed and does not corrupt the
// log for later resumes.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "varp/sim/config.hpp"
#include "varp/studies/engine/parallel.hpp"
#include "varp/model/random.hpp"
#include "read_file.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;
using engine::Evaluator;

using testing_support::read_file;

/// A deterministic row with uneven cost, so that threads finish out of index order.
std::string row_of(std::size_t i) {
  const auto spin = std::chrono::microseconds(derive_seed(7, i) % 400);
  const auto until = std::chrono::steady_clock::now() + spin;
  while (std::chrono::steady_clock::now() < until) {
  }
  return std::to_string(i) + "," + std::to_string(derive_seed(3, i));
}

std::vector<std::string> expected_rows(std::size_t n) {
  std::vector<std::string> r;
  for (std::size_t i = 0; i < n; ++i) r.push_back(row_of(i));
  return r;
}

class study_engine : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("varp_study_engine_test-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path out() const { return dir_ / "out"; }
  fs::path partial() const { return dir_ / "out.partial"; }
  fs::path log() const { return partial() / "rows-r0.log"; }

  static std::size_t lines(const std::string& text) {
    return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  }

  fs::path dir_;
};

TEST_F(study_engine, RowsComeInIndexOrderAndDoNotDependOnTheThreadCount) {
  constexpr std::size_t n = 200;
  const auto expected = expected_rows(n);
  for (const int jobs : {1, 2, 4}) {
    Evaluator ev("test", out(), "fingerprint", jobs, false);
    std::atomic<std::size_t> calls{0};
    const auto rows = ev.run("rows", n, [&](std::size_t i) {
      ++calls;
      return row_of(i);
    });
    EXPECT_EQ(rows, expected) << "jobs " << jobs;
    EXPECT_EQ(calls.load(), n);
    EXPECT_EQ(ev.evaluated(), n);
    EXPECT_EQ(ev.resumed(), 0u);
    // Every item logged exactly once.
    const std::string text = read_file(log());
    EXPECT_EQ(lines(text), n) << "jobs " << jobs;
    ev.finish();
    EXPECT_FALSE(fs::exists(partial())) << "finish() removes the partial directory";
  }
}

TEST_F(study_engine, InterruptedRunKeepsItsRowsAndTheRerunEvaluatesOnlyTheMissingOnes) {
  constexpr std::size_t n = 120, k = 70;
  for (const int jobs : {1, 2}) {
    SCOPED_TRACE("jobs " + std::to_string(jobs));
    fs::remove_all(partial());
    {
      Evaluator ev("test", out(), "fingerprint", jobs, false);
      EXPECT_THROW(ev.run("rows", n,
                          [&](std::size_t i) {
                            if (i == k) throw std::runtime_error("interrupted at k");
                            return row_of(i);
                          }),
                   std::runtime_error);
    }
    const std::string text = read_file(log());
    const std::size_t logged = lines(text);
    EXPECT_GE(logged, jobs == 1 ? k : 1u) << "rows finished before the failure stay logged";
    EXPECT_LT(logged, n);
    EXPECT_EQ(text.find(std::to_string(k) + "\t"), std::string::npos) << "the failed item is not logged";

    Evaluator again("test", out(), "fingerprint", jobs, false);
    std::set<std::size_t> called;
    std::mutex mu;
    const auto rows = again.run("rows", n, [&](std::size_t i) {
      std::lock_guard<std::mutex> lock(mu);
      called.insert(i);
      return row_of(i);
    });
    EXPECT_EQ(rows, expected_rows(n));
    EXPECT_EQ(called.size(), n - logged);
    EXPECT_TRUE(called.count(k));
    EXPECT_EQ(again.evaluated(), n - logged);
    EXPECT_EQ(again.resumed(), logged);
    // The logged items were not recomputed.
    for (std::size_t i = 0; i < (jobs == 1 ? k : 0); ++i) EXPECT_FALSE(called.count(i)) << i;
    again.finish();
  }
}

TEST_F(study_engine, AnotherFingerprintIsRefusedNamingOutAndLeavesThePartialRunAlone) {
  {
    Evaluator ev("test", out(), "configuration A", 1, false);
    EXPECT_THROW(ev.run("rows", 50,
                        [](std::size_t i) {
                          if (i == 20) throw std::runtime_error("stop");
                          return row_of(i);
                        }),
                 std::runtime_error);
  }
  const std::string fp = read_file(partial() / "fingerprint");
  const std::string text = read_file(log());
  try {
    Evaluator ev("test", out(), "configuration B", 1, false);
    FAIL() << "a different fingerprint was accepted";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("--out:", 0), 0u) << msg;
    EXPECT_NE(msg.find("different configuration"), std::string::npos) << msg;
    EXPECT_NE(msg.find(partial().string()), std::string::npos) << msg;
  }
  EXPECT_EQ(read_file(partial() / "fingerprint"), fp);
  EXPECT_EQ(read_file(log()), text);
  // The original configuration still resumes.
  Evaluator ev("test", out(), "configuration A", 1, false);
  EXPECT_EQ(ev.run("rows", 50, row_of), expected_rows(50));
  EXPECT_EQ(ev.resumed(), 20u);
}

TEST_F(study_engine, TruncatedLastLogLineIsRecomputedAndDoesNotCorruptLaterResumes) {
  constexpr std::size_t n = 40;
  {
    Evaluator ev("test", out(), "fp", 1, false);
    EXPECT_THROW(ev.run("rows", n,
                        [](std::size_t i) {
                          if (i == 10) throw std::runtime_error("stop");
                          return row_of(i);
                        }),
                 std::runtime_error);
  }
  // Cut the last line (item 9) in the middle, as a kill during the write would.
  const std::string text = read_file(log());
  ASSERT_EQ(lines(text), 10u);
  fs::resize_file(log(), text.size() - 4);
  {
    Evaluator ev("test", out(), "fp", 1, false);
    EXPECT_THROW(ev.run("rows", n,
                        [&](std::size_t i) {
                          if (i == 25) throw std::runtime_error("stop again");
                          return row_of(i);
                        }),
                 std::runtime_error);
    EXPECT_EQ(ev.resumed(), 9u) << "the truncated line of item 9 is not a row";
  }
  // Third run: everything before 25 must come back right, including item 9 (recomputed by the
  // second run, appended after the truncated line).
  Evaluator ev("test", out(), "fp", 1, false);
  std::vector<std::size_t> called;
  const auto rows = ev.run("rows", n, [&](std::size_t i) {
    called.push_back(i);
    return row_of(i);
  });
  EXPECT_EQ(rows, expected_rows(n));
  EXPECT_EQ(ev.resumed(), 25u);
  ASSERT_FALSE(called.empty());
  EXPECT_EQ(called.front(), 25u);
  // Every line of the log is a complete, correct record.
  std::istringstream in(read_file(log()));
  std::string line;
  while (std::getline(in, line)) {
    const auto tab = line.find('\t');
    ASSERT_NE(tab, std::string::npos) << line;
    EXPECT_EQ(line.substr(tab + 1), row_of(std::stoul(line.substr(0, tab)))) << line;
  }
}

TEST_F(study_engine, TruncatedLineIsIgnoredAndItsItemRecomputed) {
  {
    Evaluator ev("test", out(), "fp", 1, false);
    EXPECT_THROW(ev.run("rows", 10,
                        [](std::size_t i) {
                          if (i == 5) throw std::runtime_error("stop");
                          return row_of(i);
                        }),
                 std::runtime_error);
  }
  std::ofstream(log(), std::ios::app | std::ios::binary) << "7\t" << row_of(7).substr(0, 3);  // no newline
  Evaluator ev("test", out(), "fp", 1, false);
  std::vector<std::size_t> called;
  const auto rows = ev.run("rows", 10, [&](std::size_t i) {
    called.push_back(i);
    return row_of(i);
  });
  EXPECT_EQ(rows, expected_rows(10));
  EXPECT_EQ(called, (std::vector<std::size_t>{5, 6, 7, 8, 9}));
}

TEST_F(study_engine, OutWithATrailingSlashKeepsThePartialDirectoryBesideIt) {
  Evaluator ev("test", out().string() + "/", "fp", 1, false);
  ev.run("rows", 3, row_of);
  EXPECT_TRUE(fs::exists(partial() / "fingerprint"));
  EXPECT_FALSE(fs::exists(out())) << "nothing is created inside --out itself";
  ev.finish();
  EXPECT_FALSE(fs::exists(partial()));
}

}  // namespace
}  // namespace varp
