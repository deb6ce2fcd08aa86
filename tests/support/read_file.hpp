// Test support: the whole content of a file, as bytes.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace varp::testing_support {

/// The content of `p` (empty if it cannot be read: the assertions on it then fail).
inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace varp::testing_support
