// The scheme table of scheme_info.hpp, derived from the type list of registry.hpp.
#include "varp/integrators/scheme_info.hpp"

#include <stdexcept>

#include "varp/integrators/registry.hpp"

namespace varp {

const std::vector<SchemeInfo>& scheme_table() {
  static const std::vector<SchemeInfo> table = []<class... S>(SchemeList<S...>) {
    return std::vector<SchemeInfo>{detail::info_of<S>()...};
  }(Schemes{});
  return table;
}

const std::vector<std::string>& scheme_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& s : scheme_table()) v.push_back(s.name);
    return v;
  }();
  return names;
}

std::string scheme_list_text() {
  std::string valid;
  for (const auto& n : scheme_names()) valid += (valid.empty() ? "" : ", ") + n;
  return valid;
}

const SchemeInfo& scheme_info(std::string_view name) {
  for (const auto& s : scheme_table())
    if (s.name == name) return s;
  throw std::invalid_argument("unknown integrator '" + std::string(name) + "'");
}

const std::vector<std::string>& default_study_schemes() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& s : scheme_table())
      if (!s.negative_control) v.push_back(s.name);
    return v;
  }();
  return names;
}

}  // namespace varp
