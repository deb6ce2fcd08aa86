// Test support: one number of a JSON document the command wrote (summary.json, manifest.json),
// found by its key, without a JSON parser: the files are flat enough for a text search.
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>

namespace varp::testing_support {

/// The number after the first `"key":` in `json`; NaN if the key is absent, its value is null, or
/// it is not a number.
inline double json_number(const std::string& json, const std::string& key) {
  const std::string quoted = "\"" + key + "\":";
  const std::size_t k = json.find(quoted);
  if (k == std::string::npos) return std::nan("");
  const char* begin = json.c_str() + k + quoted.size();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  return end == begin ? std::nan("") : v;
}

}  // namespace varp::testing_support
