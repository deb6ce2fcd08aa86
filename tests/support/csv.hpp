// Test support: a CSV file written by a study (sweep.csv, drag_sweep.csv, ...) as a header and rows
// of cells. No quoting: those files never need it.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "read_file.hpp"

namespace varp::testing_support {

/// The `sep`-separated fields of a line ("a,,b" -> a, "", b; "" -> one empty field).
inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> v;
  std::size_t start = 0;
  for (;;) {
    const std::size_t k = s.find(sep, start);
    v.push_back(s.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (k == std::string::npos) return v;
    start = k + 1;
  }
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> lines;  // the rows as written, without the header
  /// The index of column `name`; a test that asks for a column the file lacks fails.
  std::size_t col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "no column " << name;
    return 0;
  }
  double num(std::size_t row, const std::string& name) const { return std::stod(rows.at(row).at(col(name))); }
};

inline Csv read_csv(const std::filesystem::path& p) {
  Csv c;
  std::istringstream in(read_file(p));
  std::string line;
  if (std::getline(in, line)) c.header = split(line, ',');
  while (std::getline(in, line)) {
    c.lines.push_back(line);
    c.rows.push_back(split(line, ','));
  }
  return c;
}

}  // namespace varp::testing_support
