#include "varp/sim/laws.hpp"

#include <algorithm>
#include <stdexcept>

#include "varp/sim/system_model.hpp"

namespace varp {

namespace detail {
LawRow double_varp_row();         // law_double_varp.cpp
LawRow double_varp_damped_row();  // law_double_varp.cpp
LawRow so3_varp_full_row();       // law_so3_varp_full.cpp
LawRow geometric_se3_row();       // law_geometric_se3.cpp
}  // namespace detail

namespace {
std::vector<LawRow>& mutable_law_table() {
  static std::vector<LawRow> table{detail::double_varp_row(), detail::double_varp_damped_row(),
                                   detail::so3_varp_full_row(), detail::geometric_se3_row()};
  return table;
}
}  // namespace

const std::vector<LawRow>& law_table() { return mutable_law_table(); }

namespace {
std::vector<std::string>& mutable_law_names() {
  static std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& r : law_table()) v.push_back(r.name);
    return v;
  }();
  return names;
}
}  // namespace


const LawRow* find_law(const std::string& name) {
  for (const auto& r : law_table())
    if (r.name == name) return &r;
  return nullptr;
}

void register_law(LawRow row) {
  if (row.name.empty() || !row.make) throw std::invalid_argument("register_law: a law needs a name and a factory");
  if (find_law(row.name)) throw std::invalid_argument("register_law: the law '" + row.name + "' exists");
  mutable_law_names().push_back(row.name);
  mutable_law_table().push_back(std::move(row));
}

const std::vector<std::string>& law_names() { return mutable_law_names(); }

const std::vector<PlantRow>& plant_table() {
  static const std::vector<PlantRow> table = []<class... P>(PlantList<P...>) {
    return std::vector<PlantRow>{PlantRow{P::name, P::doc}...};
  }(Plants{});
  return table;
}

const std::vector<std::string>& plant_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& r : plant_table()) v.push_back(r.name);
    return v;
  }();
  return names;
}

std::unique_ptr<System> make_system(const Config& cfg) {
  const LawRow* law = find_law(cfg.controller.law);
  if (!law) throw ConfigError("--controller.law: unknown control law '" + cfg.controller.law + "'");
  return law->make(cfg);
}

}  // namespace varp
