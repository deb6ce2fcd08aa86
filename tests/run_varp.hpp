// Test support: run the built `varp` binary (VARP_EXE) in a fresh working directory, as a user
// would, and read what it wrote.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace varp::testing_support {

namespace fs = std::filesystem;

struct CommandResult {
  int code = -1;
  std::string out, err;
};

inline std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// A fixture with a fresh working directory per test, removed afterwards.
class VarpCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "-" + info->name();
    for (auto& ch : name)
      if (ch == '/') ch = '_';
    dir_ = fs::temp_directory_path() / ("varp_test-" + std::to_string(::getpid()) + "-" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  /// Run `[env] varp ARGS` (ARGS as shell words) in the working directory.
  CommandResult run(const std::string& args, const std::string& env = "") const {
    const std::string cmd = "cd '" + dir_.string() + "' && " + env + " '" VARP_EXE "' " + args +
                            " > stdout.txt 2> stderr.txt";
    const int status = std::system(cmd.c_str());
    CommandResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_file(dir_ / "stdout.txt");
    r.err = read_file(dir_ / "stderr.txt");
    return r;
  }
  fs::path path(const std::string& rel) const { return dir_ / rel; }
  std::string file(const std::string& rel) const { return read_file(dir_ / rel); }

  fs::path dir_;
};

}  // namespace varp::testing_support
