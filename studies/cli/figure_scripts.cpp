// The runner of the figure scripts (figure_scripts.hpp), shared by `varp plot` and `varp reproduce`.
#include "varp/studies/cli/figure_scripts.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "varp/sim/text.hpp"

namespace varp::cli {

namespace fs = std::filesystem;

fs::path plots_dir() {
  const char* env = std::getenv("VARP_PLOTS_DIR");
  return fs::path(env && *env ? env : VARP_PLOTS_DIR);
}

fs::path python_path() {
  const char* env = std::getenv("VARP_PYTHON");
  return fs::path(env && *env ? env : "/usr/bin/python3");
}

namespace {

std::string wait_status_text(int rc) {
  return rc == -1            ? std::string("could not be waited for")
         : WIFEXITED(rc)     ? "exit status " + std::to_string(WEXITSTATUS(rc))
         : WIFSIGNALED(rc)   ? "killed by signal " + std::to_string(WTERMSIG(rc))
                             : "wait status " + std::to_string(rc);
}

/// Echo one line of a script's stdout and keep the file of a `wrote PATH` line.
void take_line(std::string line, std::ostream* echo, std::vector<fs::path>& wrote) {
  if (!line.empty() && line.back() == '\n') line.pop_back();
  if (echo) *echo << line << '\n';
  const std::string prefix = "wrote ";
  if (line.rfind(prefix, 0) == 0 && line.size() > prefix.size())
    wrote.emplace_back(line.substr(prefix.size()));
}

}  // namespace

std::vector<fs::path> run_figure_script(const std::string& script, const std::vector<std::string>& args,
                                        std::ostream* echo, const std::string& hint) {
  const fs::path python = python_path();
  if (::access(python.c_str(), X_OK) != 0)
    throw std::runtime_error("the figures need Python 3 with matplotlib and numpy, and the interpreter " +
                             text::quoted(python.string()) + " cannot be run (" + std::strerror(errno) +
                             "): install python3-matplotlib and python3-numpy (scripts/setup.sh), or "
                             "name another interpreter in VARP_PYTHON" + hint);
  const fs::path path = plots_dir() / script;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw std::runtime_error("the figure script " + script + " is missing: " + text::quoted(path.string()) +
                             " is not a file (VARP_PLOTS_DIR names the scripts' directory)" + hint);
  std::vector<std::string> words{python.string(), "-B", path.string()};
  words.insert(words.end(), args.begin(), args.end());
  const std::string cmd = text::shell_join(words);
  std::cout.flush();
  std::cerr.flush();
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe)
    throw std::runtime_error("the figure script " + script + " could not be started (" +
                             std::strerror(errno) + "): " + cmd + hint);
  std::vector<fs::path> wrote;
  std::string line;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe)) {
    line += buf;
    if (line.back() == '\n') take_line(std::exchange(line, {}), echo, wrote);
  }
  if (!line.empty()) take_line(line, echo, wrote);
  const int rc = ::pclose(pipe);
  if (rc != 0)
    throw std::runtime_error("the figure script " + script + " failed (" + wait_status_text(rc) + "): " +
                             cmd + hint);
  return wrote;
}

}  // namespace varp::cli
