// Test support: comparison of a study's output with a golden file checked in under tests/golden/.
//
// A golden file pins published numbers (the paper catalog, one optimisation history, one set of
// convergence orders). A deliberate change of those numbers updates the golden file in the same
// commit, with the reason in the commit message: run the golden tests with VARP_UPDATE_GOLDEN=1 to
// rewrite the files from the current build, then review the diff.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace varp::testing_support {

inline std::filesystem::path golden_path(const std::string& name) {
  return std::filesystem::path(VARP_SOURCE_DIR) / "tests" / "golden" / name;
}

/// Whether this run rewrites the golden files instead of checking them (VARP_UPDATE_GOLDEN=1).
inline bool updating_golden() {
  const char* v = std::getenv("VARP_UPDATE_GOLDEN");
  return v && std::string(v) == "1";
}

/// The golden file's text; with VARP_UPDATE_GOLDEN=1, `actual` is written there first.
inline std::string golden_text(const std::string& name, const std::string& actual) {
  const auto p = golden_path(name);
  if (updating_golden()) std::ofstream(p, std::ios::binary) << actual;
  std::ifstream f(p, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// A CSV cell as a number, if it is one (the whole cell; "nan" and "inf" included).
inline bool cell_number(const std::string& s, double& x) {
  if (s.empty()) return false;
  char* end = nullptr;
  x = std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}

/// Relative difference |a - b| / max(|a|, |b|), 0 for two equal values (zeros and infinities
/// included), infinite where one is NaN and the other is not.
inline double relative_difference(double a, double b) {
  if (a == b || (std::isnan(a) && std::isnan(b))) return 0.0;
  return std::fabs(a - b) / std::max(std::fabs(a), std::fabs(b));
}

inline std::vector<std::string> csv_cells(const std::string& row) {
  std::vector<std::string> f;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t c = row.find(',', pos);
    f.push_back(row.substr(pos, c == std::string::npos ? std::string::npos : c - pos));
    if (c == std::string::npos) return f;
    pos = c + 1;
  }
}

inline std::vector<std::string> text_lines(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) v.push_back(l);
  return v;
}

/// Compare a CSV table with its golden version: the same header, the same rows in the same order;
/// the columns in `exact` (and every cell that is not a number) must match character for character,
/// every other numeric cell to `rel_tol` relative. `key` names the column that identifies a row in
/// messages.
inline void expect_csv_matches_golden(const std::string& actual, const std::string& golden,
                                      double rel_tol, const std::set<std::string>& exact,
                                      const std::string& key) {
  const auto a = text_lines(actual), g = text_lines(golden);
  ASSERT_FALSE(g.empty()) << "empty golden file";
  ASSERT_EQ(a.size(), g.size()) << "row count differs";
  const auto header = csv_cells(g[0]);
  ASSERT_EQ(csv_cells(a[0]), header) << "header differs";
  std::size_t key_col = 0;
  for (std::size_t c = 0; c < header.size(); ++c)
    if (header[c] == key) key_col = c;
  for (std::size_t r = 1; r < g.size(); ++r) {
    const auto ac = csv_cells(a[r]), gc = csv_cells(g[r]);
    ASSERT_EQ(ac.size(), gc.size()) << "row " << r;
    for (std::size_t c = 0; c < gc.size(); ++c) {
      const std::string where = gc[key_col] + " / " + header[c];
      double x = 0.0, y = 0.0;
      if (exact.count(header[c]) || !cell_number(gc[c], y) || !cell_number(ac[c], x)) {
        EXPECT_EQ(ac[c], gc[c]) << where;
      } else {
        EXPECT_LE(relative_difference(x, y), rel_tol) << where << ": " << ac[c] << " against golden " << gc[c];
      }
    }
  }
}

}  // namespace varp::testing_support
