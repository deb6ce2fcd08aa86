// The law registry (controller.law) and the plant registry (controller.plant): one row per law,
// one per plant. A law's row builds its System on every plant (system_model.hpp law_row), so a law
// registered here is available to every study, to --controller.law and to --help.
//
// To add a control law: write its header (the contract of varp/control/law.hpp), a factory
// `MyLaw make_my_law(const Config&)` and a row law_row<MyLaw, &make_my_law>("name", "doc") in
// its own translation unit, and list the row in law_table() (laws.cpp); from outside the
// library, pass the row to register_law() instead (examples/custom_law).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "varp/sim/config.hpp"

namespace varp {

class System;

struct LawRow {
  std::string name;  // controller.law
  std::string doc;   // one line for --help
  std::unique_ptr<System> (*make)(const Config& cfg) = nullptr;  // on cfg's plant
};

/// Every law: the built-in ones (the paper's first), then those added by register_law().
const std::vector<LawRow>& law_table();
/// The row named `name`, or nullptr.
const LawRow* find_law(const std::string& name);
/// Add a law at run time (before any study runs; not thread-safe). Throws std::invalid_argument
/// if the name is taken or empty.
void register_law(LawRow row);
/// The names of law_table(), in order.
const std::vector<std::string>& law_names();

struct PlantRow {
  std::string name;  // controller.plant
  std::string doc;
};
/// Every plant (system_model.hpp Plants), in order.
const std::vector<PlantRow>& plant_table();
const std::vector<std::string>& plant_names();

}  // namespace varp
