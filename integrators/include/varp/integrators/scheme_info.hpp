// What each scheme of sim.integrator is (name, order, kind), without the schemes themselves: the
// table derives from the type list `Schemes` of registry.hpp and is compiled once
// (src/scheme_info.cpp), so that code which lists, checks or describes schemes does not compile
// the steppers.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace varp {

enum class SchemeKind { fixed, adaptive, sundials };

/// What a scheme is: its nominal order (for variable-order SUNDIALS methods, the largest order the
/// method uses; for the negative control rkmk4-bad-weights, the order its structure claims), its
/// kind, and whether it chooses its own steps (then studies sweep tolerances, not steps).
struct SchemeInfo {
  std::string name;
  int order = 0;
  SchemeKind kind = SchemeKind::fixed;
  bool negative_control = false;  // a deliberately flawed scheme (studies leave it out by default)
  bool adaptive = false;          // kind != fixed
};

/// Every scheme, in the order of `Schemes`.
const std::vector<SchemeInfo>& scheme_table();

/// Their names, in the same order.
const std::vector<std::string>& scheme_names();

/// "a, b, c": the valid names, for messages.
std::string scheme_list_text();

/// Throws std::invalid_argument for an unknown name.
const SchemeInfo& scheme_info(std::string_view name);

/// The schemes a study uses when none are named: every scheme but the negative controls.
const std::vector<std::string>& default_study_schemes();

}  // namespace varp
