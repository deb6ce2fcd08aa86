// The numbers of the stability study's CSV rows (stability_rows.cpp, stability_traps.cpp): written
// as the shortest text that parses back exactly, an empty field for no value, and read back with a
// malformed field refused.
#pragma once

#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>

#include "varp/sim/number_text.hpp"

namespace varp::studies::row_text {

inline std::string num(double x) { return format_number(x); }
inline std::string num(const std::optional<double>& x) { return x ? format_number(*x) : std::string(); }

/// The number of field s, or std::runtime_error naming the row kind ("a row", "a traps row").
inline double number(const std::string& s, const char* row = "a row") {
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0')
    throw std::runtime_error("stability: malformed number '" + s + "' in " + std::string(row));
  return x;
}

/// An empty field is no value; otherwise number(s, row).
inline std::optional<double> optional_number(const std::string& s, const char* row = "a row") {
  if (s.empty()) return std::nullopt;
  return number(s, row);
}

}  // namespace varp::studies::row_text
