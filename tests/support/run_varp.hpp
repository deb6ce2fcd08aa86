// Test support: run the built `varp` binary (VARP_EXE) in a fresh working directory, as a user
// would, and read what it wrote.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "read_file.hpp"

namespace varp::testing_support {

namespace fs = std::filesystem;

struct CommandResult {
  int code = -1;
  std::string out, err;
};

/// The lines of a text (without their line breaks).
inline std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) v.push_back(l);
  return v;
}

/// The comma-separated fields of an unquoted CSV row ("a,,b" -> a, "", b).
inline std::vector<std::string> fields(const std::string& row) {
  std::vector<std::string> f;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t c = row.find(',', pos);
    f.push_back(row.substr(pos, c == std::string::npos ? std::string::npos : c - pos));
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  return f;
}

inline std::size_t count_lines(const fs::path& p) {
  const std::string t = read_file(p);
  return static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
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
    const std::string cmd = "cd '" + dir_.string() + "' && " + env + " '" + exe_ + "' " + args +
                            " > stdout.txt 2> stderr.txt";
    const int status = std::system(cmd.c_str());
    CommandResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_file(dir_ / "stdout.txt");
    r.err = read_file(dir_ / "stderr.txt");
    // In the sanitizer build a report from the command fails the test whatever it expects of the
    // exit code: a refused input exits non-zero too, so the code alone would not show it.
    EXPECT_TRUE(r.err.find("Sanitizer:") == std::string::npos &&
                r.err.find("runtime error:") == std::string::npos)
        << "varp " << args << ": sanitizer report\n" << r.err;
    return r;
  }
  fs::path path(const std::string& rel) const { return dir_ / rel; }
  std::string file(const std::string& rel) const { return read_file(dir_ / rel); }

  /// Write `text` to NAME in the working directory; returns its path.
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }

  /// Entries of the working directory whose name starts with `prefix` (outputs, temporaries).
  std::vector<std::string> entries_starting_with(const std::string& prefix) const {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string n = e.path().filename().string();
      if (n.rfind(prefix, 0) == 0) v.push_back(n);
    }
    return v;
  }

  /// Start `varp ARGS` in the background and SIGKILL it once ready(pid) holds (polled every 2 ms;
  /// pid is varp's own: the shell execs it). Returns the pid if it was killed, 0 if the command
  /// finished first.
  pid_t kill_when(const std::string& args, const std::function<bool(pid_t)>& ready) const {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const std::string cmd =
          "cd '" + dir_.string() + "' && exec '" + exe_ + "' " + args + " >/dev/null 2>&1";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    for (;;) {
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid) return 0;  // finished on its own
      if (ready(pid)) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, &status, 0);
        return WIFSIGNALED(status) ? pid : 0;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  /// Start `varp ARGS` in the background and SIGKILL it once `log` holds at least `rows` lines.
  /// Returns false if the command finished first.
  bool kill_midway(const std::string& args, const fs::path& log, std::size_t rows) const {
    return kill_when(args, [&](pid_t) { return fs::exists(log) && count_lines(log) >= rows; }) != 0;
  }

  /// Start `varp ARGS` in the background and SIGKILL it once the path `where(pid)` exists (pid:
  /// varp's, for the paths named after it, `OUT.tmp-<pid>`). Returns the pid, or 0 if the command
  /// finished first.
  pid_t kill_once_exists(const std::string& args, const std::function<fs::path(pid_t)>& where) const {
    return kill_when(args, [&](pid_t pid) {
      std::error_code ec;
      return fs::exists(fs::symlink_status(where(pid), ec));
    });
  }

  fs::path dir_;
  std::string exe_ = VARP_EXE;  // the binary run() and kill_when() start
};

}  // namespace varp::testing_support
