// Help matches behaviour: every option a command's --help lists is accepted by that command. The
// options are read from the help text itself (not from a list kept here), and each is given, with
// a valid value, to `varp <command> ... --check`, which reads and checks every option and the
// configuration as a run does, up to the first flight, and stops. An option the help offers but
// the command refuses (as `compare --scenario` once was) fails here, naming both.
#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "run_varp.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/parameters.hpp"

namespace varp {
namespace {

using testing_support::CommandResult;

/// One option line of a boost help text: `  -j [ --jobs ] N (=0)   description`.
struct HelpOption {
  std::string name;                  // "jobs"
  bool takes_value = false;          // a value name follows the option
  std::optional<std::string> given;  // the default boost shows as (=...)
  std::string description;           // the first line of it
};

std::vector<HelpOption> parse_help(const std::string& help) {
  static const std::regex line(R"(^  (?:-\w \[ )?--([A-Za-z0-9_.-]+)(?: \])?( [^ (][^ ]*)?(?: \(=([^)]*)\))?(?:  +(.*))?$)");
  std::vector<HelpOption> options;
  std::istringstream in(help);
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (!std::regex_match(l, m, line)) continue;
    HelpOption o{m[1], m[2].matched, std::nullopt, m[4]};
    if (m[3].matched) o.given = m[3];
    options.push_back(o);
  }
  return options;
}

/// Arguments, as "name" -> value ("" for a switch).
using Args = std::map<std::string, std::string>;

/// A command's modes: the options that select one (sweep's --method, stability's --analyses,
/// optimize's --robust) and what each mode needs besides. The help marks a mode's options with its name ("lhs: ...").
struct Mode {
  std::string name;  // as the help's prefix names it
  Args args;
};

std::vector<Mode> modes_of(const std::string& command) {
  if (command == "sweep")
    return {{"list", {{"method", "list"}, {"points", "C1=2"}}},
            {"vector", {{"method", "vector"}, {"from", "C1=1"}, {"to", "C1=2"}, {"steps", "2"}}},
            {"centered", {{"method", "centered"}, {"center", "C1=2"}, {"step-sizes", "C1=0.5"}, {"steps-per-axis", "1"}}},
            {"grid", {{"method", "grid"}, {"bounds", "C1=1:3"}, {"partitions", "2"}}},
            {"lhs", {{"method", "lhs"}, {"bounds", "C1=1:3"}, {"samples", "3"}}}};
  if (command == "optimize") return {{"", {}}, {"robust", {{"robust", "3"}}}};
  if (command == "stability")
    return {{"hover", {}}, {"drag", {}}, {"dt", {{"analyses", "dt"}}}, {"gains", {{"analyses", "gains"}}},
            {"basin", {{"analyses", "basin"}}}};
  return {{"", {}}};
}

/// Options that exclude each other: testing one drops the other from its mode's arguments.
const std::map<std::string, std::string> kAlternatives{{"points-file", "points"}};

/// A valid value for an option the help shows without a default.
const std::map<std::string, std::string> kSampleValues{
    {"out", "o"},           {"scenario", "above"},    {"config", "layer.ini"},  {"schemes", "lie-euler"},
    {"variants", "double-varp/world"}, {"method", "list"}, {"points", "C1=2"},   {"points-file", "points.csv"},
    {"from", "C1=1"},       {"to", "C1=2"},           {"steps", "2"},           {"center", "C1=2"},
    {"step-sizes", "C1=0.5"}, {"steps-per-axis", "1"}, {"bounds", "C1=1:3"},    {"partitions", "2"},
    {"responses", "final_distance"}, {"laws", "double-varp"}, {"scenarios", "above"}, {"params", "gains.C1"},
    {"linear", "gains.C1"}, {"max-tilt", "30"}, {"min-clearance", "0.1"}, {"plant", "rotors"}, {"robust", "3"},
    {"vary", "gains.C1=2;3"}};

/// The mode an option belongs to, from its description's prefix ("grid, lhs: bounds" -> grid).
const Mode& mode_for(const std::vector<Mode>& modes, const HelpOption& o) {
  for (const auto& m : modes) {
    if (m.name.empty()) continue;
    const std::size_t colon = o.description.find(':');
    if (colon == std::string::npos) break;
    const std::string prefix = o.description.substr(0, colon);
    if (std::regex_search(prefix, std::regex("(^|, )" + m.name + "$")) ||
        std::regex_search(prefix, std::regex("^" + m.name + "(,|$)")))
      return m;
  }
  return modes.front();
}

std::string shell_word(const std::string& s) { return "'" + s + "'"; }

class help_matches_behaviour : public testing_support::VarpCommandTest,
                               public ::testing::WithParamInterface<std::string> {};

TEST_P(help_matches_behaviour, EveryOptionTheHelpListsIsAccepted) {
  const std::string command = GetParam();
  write("layer.ini", "[gains]\nC1 = 3\n");
  write("points.csv", "gains.C1\n2\n");
  const CommandResult help = run(command + " --help");
  ASSERT_EQ(help.code, 0) << help.err;
  const std::vector<HelpOption> options = parse_help(help.out);
  ASSERT_GT(options.size(), param_table().size()) << "the help's options were not found:\n" << help.out;
  // The value a parameter takes in the default base scenario is valid for every command.
  const Config base = scenario_config("horizontal");
  const std::vector<Mode> modes = modes_of(command);
  int tried = 0;
  for (const HelpOption& o : options) {
    if (o.name == "help" || o.name == "check") continue;
    Args args = mode_for(modes, o).args;
    if (const auto alt = kAlternatives.find(o.name); alt != kAlternatives.end()) args.erase(alt->second);
    std::string value;
    if (const ParamSpec* p = find_param(o.name)) {
      value = p->get(base);
    } else if (o.given) {
      value = *o.given;
    } else if (o.takes_value) {
      const auto v = kSampleValues.find(o.name);
      ASSERT_NE(v, kSampleValues.end()) << "varp " << command << " --" << o.name
                                        << ": give the test a valid value for it (kSampleValues)";
      value = v->second;
    }
    args[o.name] = value;
    if (!args.count("out")) args["out"] = "o";
    std::string line = command + " --check";
    for (const auto& [k, v] : args) line += " --" + k + (o.takes_value || k != o.name ? "=" + shell_word(v) : "");
    const CommandResult r = run(line);
    EXPECT_EQ(r.code, 0) << "varp " << command << " --help lists --" << o.name << ", but `varp " << line
                         << "` refuses it:\n" << r.err;
    if (o.name != "quiet") {
      EXPECT_NE(r.out.find("nothing run (--check)"), std::string::npos) << line << "\n" << r.out;
    }
    ++tried;
  }
  EXPECT_GT(tried, static_cast<int>(param_table().size()));
}

INSTANTIATE_TEST_SUITE_P(Commands, help_matches_behaviour,
                         ::testing::Values("simulate", "converge", "stability", "montecarlo", "sweep", "compare",
                                           "optimize", "reproduce"));

TEST(HelpParser, ReadsNamesValuesAndDefaultsOfBoostsLayout) {
  const auto o = parse_help(
      "Options:\n  -h [ --help ]        print this help\n  --out DIR            results directory\n"
      "  -j [ --jobs ] N (=0)  threads\n  --dts arg (=0.04,0.02)\n  --x-log              spacing\n"
      "                       a continuation line --not-an-option\n");
  ASSERT_EQ(o.size(), 5u);
  EXPECT_EQ(o[0].name, "help");
  EXPECT_FALSE(o[0].takes_value);
  EXPECT_EQ(o[1].name, "out");
  EXPECT_TRUE(o[1].takes_value);
  EXPECT_FALSE(o[1].given);
  EXPECT_EQ(o[2].name, "jobs");
  EXPECT_EQ(o[2].given.value_or(""), "0");
  EXPECT_EQ(o[3].given.value_or(""), "0.04,0.02");
  EXPECT_FALSE(o[4].takes_value);
}

}  // namespace
}  // namespace varp
