// The parameter registry (studies/params.hpp): names and docs, strict parsing with messages that
// name the option, INI round trips that reproduce every parameter exactly, INI error locations,
// and the semantic checks of validate(): every row's own check, then the cross checks.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include "varp/integrators/scheme_info.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/suggest.hpp"
#include "varp/sim/ini.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;

/// A fresh directory for one test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("varp_config_test-" + std::to_string(::getpid()) + "-" + info->test_suite_name() + "-" +
             info->name());
    std::string n = path_.filename().string();
    for (auto& ch : n)
      if (ch == '/') ch = '_';
    path_ = path_.parent_path() / n;
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

 private:
  fs::path path_;
};

/// The ConfigError message of f(), or "" if it does not throw.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

void expect_same_parameters(const Config& a, const Config& b) {
  for (const auto& p : param_table()) EXPECT_EQ(p.get(a), p.get(b)) << p.name;
}

Config round_trip_through_ini_file(const Config& c, const TempDir& dir) {
  const fs::path f = dir.write("round_trip.ini", to_ini(c));
  Config back;
  load_ini(back, f);
  return back;
}

/// A configuration where every parameter differs from its default, numbers with 17 significant
/// digits, extreme magnitudes and every list non-empty.
Config unusual_config() {
  Config c;
  double k = 1.0;
  for (const auto& p : param_table()) {
    if (p.number) *p.number(c) = (1.0 / 3.0 + k++) * 1.2345678901234567e-3;
  }
  c.vehicle.drag = Vec3(0.1 + 1e-16, 1.0 / 7.0, 2.5e-310);  // a subnormal component
  c.controller.tau2_frame = Tau2Frame::body;
  c.init.q = Vec3(-1.0 / 3.0, 2.0 / 3.0, -0.0);
  c.init.v = Vec3(1e300, -1e-300, 0.1);
  c.init.rotvec = Vec3(0.1, 0.2, 0.30000000000000004);
  c.init.omega = Vec3(std::nextafter(1.0, 2.0), -std::nextafter(1.0, 0.0), 123456789.123456789);
  c.init.random = true;
  c.target.q = Vec3(2.0, 1.5, 3.0);
  c.target.list = {Vec3(1.0 / 9.0, 2.0, 3.0), Vec3(-4.0, 5.5, 6.0e-7)};
  c.target.mode = TargetMode::timed;
  c.target.times = {0.1, 1.0 / 3.0, 7.25};
  c.disturbance.impulses = {Impulse{10.0, 0.0, Vec3(2.9, -1.7, 2.2)},
                            Impulse{25.0 / 3.0, 0.03, Vec3(-2.4, 3.1, -1.3)}};
  c.wind.mean = Vec3(-2.0 / 3.0, 1e-9, 0.5);
  c.wind.turbulence = Turbulence::severe;
  c.sim.integrator = "euler-embedded";
  c.sim.seed = std::numeric_limits<std::uint64_t>::max();
  c.sim.record_every = 7;
  c.scenario = "above";
  return c;
}

/// A test-name suffix from the first parameter name and the index ("sim_dt_3").
template <class P>
std::string test_name(const P& p, std::size_t index) {
  std::string n;
  if constexpr (requires { p.name; })
    n = p.name;
  else
    n = p.set.front().first;
  for (auto& ch : n)
    if (ch == '.') ch = '_';
  return n + "_" + std::to_string(index);
}

// ---------------------------------------------------------------------------------------------
// The table
// ---------------------------------------------------------------------------------------------

TEST(config_table, EveryParameterHasAUniqueSectionKeyNameAndADoc) {
  std::set<std::string> names;
  for (const auto& p : param_table()) {
    EXPECT_TRUE(names.insert(p.name).second) << "duplicate " << p.name;
    const auto dot = p.name.find('.');
    EXPECT_NE(dot, std::string::npos) << p.name;
    EXPECT_EQ(p.name.find('.', dot + 1), std::string::npos) << p.name;
    EXPECT_FALSE(p.section().empty()) << p.name;
    EXPECT_FALSE(p.key().empty()) << p.name;
    EXPECT_GE(p.doc.size(), 8u) << p.name << " has no doc";
    EXPECT_EQ(p.doc.find('\n'), std::string::npos) << p.name << ": doc is not one line";
    EXPECT_TRUE(p.get && p.set) << p.name;
    EXPECT_EQ(p.number != nullptr, p.type == ParamType::number) << p.name;
  }
}

TEST(config_table, ContainsEveryRequiredName) {
  const char* required[] = {
      "vehicle.mass", "vehicle.Jx", "vehicle.Jy", "vehicle.Jz", "vehicle.b", "vehicle.gamma",
      "vehicle.JR", "vehicle.r", "vehicle.g", "vehicle.drag", "vehicle.w_min", "vehicle.w_max",
      "gains.C1", "gains.l1", "gains.C2", "gains.l2", "gains.Ceta", "gains.mu",
      "controller.law", "controller.tau2_frame",
      "init.q", "init.v", "init.rotvec", "init.omega", "init.random", "init.tilt_max_deg",
      "init.omega_max", "init.v_max",
      "target.q", "target.list", "target.mode", "target.radius", "target.times", "target.gap_min",
      "target.gap_max",
      "disturbance.impulses", "disturbance.duration",
      "sim.integrator", "sim.dt", "sim.tf", "sim.seed", "sim.record_every", "sim.arrive_tol",
      "sim.max_dist", "init.yaw_max_deg", "sim.rtol", "sim.atol", "sim.dt_max", "sim.dt_min",
      "sim.psi_max"};
  for (const char* n : required) EXPECT_NE(find_param(n), nullptr) << n;
}

std::string source(const std::string& relative) {
  std::ifstream f(fs::path(VARP_SOURCE_DIR) / relative);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// Field names of `struct NAME { ... };` in a header: members declared as `TYPE name = ...;`.
std::vector<std::string> struct_fields(const std::string& text, const std::string& name) {
  const auto begin = text.find("struct " + name + " {");
  const auto end = text.find("\n};", begin);
  std::vector<std::string> fields;
  if (begin == std::string::npos || end == std::string::npos) return fields;
  static const std::regex member(R"(^\s+(?:double|int|bool|Vec3|std::\w+(?:<\w+>)?)\s+(\w+)\s*=)");
  std::istringstream lines(text.substr(begin, end - begin));
  std::string line;
  std::smatch m;
  while (std::getline(lines, line))
    if (std::regex_search(line, m, member)) fields.push_back(m[1]);
  return fields;
}

// A field added to Config (or to VehicleParams, Gains, Se3Gains) must get a registry entry: the parameter
// names in config.hpp's field comments, and the members of the lib structs, all have one.
TEST(config_table, CoversEveryFieldNamedInTheHeaders) {
  const std::string config = source("lib/sim/config.hpp");
  ASSERT_FALSE(config.empty());
  static const std::regex named(
      R"(;\s*//\s*((?:vehicle|gains|controller|sensor|init|target|disturbance|wind|sim)\.\w+))");
  int n = 0;
  for (auto it = std::sregex_iterator(config.begin(), config.end(), named); it != std::sregex_iterator(); ++it) {
    EXPECT_NE(find_param((*it)[1].str()), nullptr) << (*it)[1].str() << " is not in param_table()";
    ++n;
  }
  EXPECT_GE(n, 30);
  const auto vehicle = struct_fields(source("lib/include/varp/model/vehicle.hpp"), "VehicleParams");
  EXPECT_GE(vehicle.size(), 12u);
  for (const auto& f : vehicle) EXPECT_NE(find_param("vehicle." + f), nullptr) << "vehicle." << f;
  const auto gains = struct_fields(source("lib/include/varp/control/varp_gains.hpp"), "Gains");
  EXPECT_GE(gains.size(), 6u);
  for (const auto& f : gains) EXPECT_NE(find_param("gains." + f), nullptr) << "gains." << f;
  const auto se3 = struct_fields(source("lib/include/varp/control/se3_gains.hpp"), "Se3Gains");
  EXPECT_EQ(se3.size(), 4u);
  for (const auto& f : se3) EXPECT_NE(find_param("gains.se3_" + f), nullptr) << "gains.se3_" << f;
}

TEST(config_table, SectionsAreContiguous) {
  // to_ini groups by section: a section must not reappear after another one.
  std::vector<std::string> order;
  for (const auto& p : param_table())
    if (order.empty() || order.back() != p.section()) order.push_back(p.section());
  const std::set<std::string> unique(order.begin(), order.end());
  EXPECT_EQ(unique.size(), order.size());
}

// ---------------------------------------------------------------------------------------------
// Round trips
// ---------------------------------------------------------------------------------------------

TEST(config_round_trip, GetThenSetReproducesEveryParameter) {
  const Config a = unusual_config();
  for (const auto& p : param_table()) {
    Config b;
    set_param(b, p.name, get_param(a, p.name));
    EXPECT_EQ(get_param(b, p.name), get_param(a, p.name)) << p.name;
  }
}

TEST(config_round_trip, ToIniThenLoadIniReproducesDefaults) {
  TempDir dir;
  const Config a;
  expect_same_parameters(round_trip_through_ini_file(a, dir), a);
}

TEST(config_round_trip, ToIniThenLoadIniReproducesManyDigitNonDefaultValuesExactly) {
  TempDir dir;
  const Config a = unusual_config();
  const Config b = round_trip_through_ini_file(a, dir);
  expect_same_parameters(b, a);
  // Bit-exact doubles, not only equal texts.
  for (const auto& p : param_table()) {
    if (!p.number) continue;
    Config ca = a, cb = b;
    EXPECT_EQ(std::memcmp(p.number(ca), p.number(cb), sizeof(double)), 0) << p.name;
  }
  EXPECT_EQ(b.vehicle.drag, a.vehicle.drag);
  EXPECT_TRUE(std::signbit(b.init.q.z()));
  EXPECT_EQ(b.init.omega, a.init.omega);
  EXPECT_EQ(b.target.times, a.target.times);
  ASSERT_EQ(b.disturbance.impulses.size(), 2u);
  EXPECT_EQ(b.disturbance.impulses[1].t_hit, a.disturbance.impulses[1].t_hit);
  EXPECT_EQ(b.disturbance.impulses[1].duration, 0.03);
  EXPECT_EQ(b.sim.seed, std::numeric_limits<std::uint64_t>::max());
}

TEST(config_round_trip, ToIniThenLoadIniReproducesEveryCatalogScenario) {
  TempDir dir;
  for (const auto& s : scenario_catalog()) {
    Config a;
    apply_scenario(a, s.name);
    SCOPED_TRACE(s.name);
    expect_same_parameters(round_trip_through_ini_file(a, dir), a);
  }
}

TEST(config_round_trip, ToIniRecordsTheScenarioAsAComment) {
  Config a;
  apply_scenario(a, "above");
  const std::string ini = to_ini(a);
  EXPECT_NE(ini.find("# scenario: above\n"), std::string::npos) << ini;
}

TEST(config_round_trip, EmptyListsRoundTripAsEmpty) {
  Config a = unusual_config();
  a.target.list.clear();
  a.target.times.clear();
  a.disturbance.impulses.clear();
  Config b = unusual_config();
  load_ini_text(b, to_ini(a), "text");
  EXPECT_TRUE(b.target.list.empty());
  EXPECT_TRUE(b.target.times.empty());
  EXPECT_TRUE(b.disturbance.impulses.empty());
}

// ---------------------------------------------------------------------------------------------
// Parsing
// ---------------------------------------------------------------------------------------------

TEST(config_parse, AcceptsTheDocumentedFormats) {
  Config c;
  set_param(c, "sim.dt", " 1e-3 ");
  EXPECT_EQ(c.sim.dt, 1e-3);
  set_param(c, "gains.C1", "+2.5");
  EXPECT_EQ(c.gains.C1, 2.5);
  set_param(c, "init.q", "1, -2.5,3e1");
  EXPECT_EQ(c.init.q, Vec3(1.0, -2.5, 30.0));
  set_param(c, "target.list", "1,2,3; 4,5,6");
  ASSERT_EQ(c.target.list.size(), 2u);
  EXPECT_EQ(c.target.list[1], Vec3(4.0, 5.0, 6.0));
  set_param(c, "target.list", "");
  EXPECT_TRUE(c.target.list.empty());
  set_param(c, "target.times", "5, 10.5, 20");
  EXPECT_EQ(c.target.times, (std::vector<double>{5.0, 10.5, 20.0}));
  set_param(c, "disturbance.impulses", "10:2.9,-1.7,2.2; 25:-2.4,3.1,-1.3:0.05");
  ASSERT_EQ(c.disturbance.impulses.size(), 2u);
  EXPECT_EQ(c.disturbance.impulses[0].t_hit, 10.0);
  EXPECT_EQ(c.disturbance.impulses[0].F, Vec3(2.9, -1.7, 2.2));
  EXPECT_EQ(c.disturbance.impulses[0].duration, 0.0);
  EXPECT_EQ(c.disturbance.impulses[1].duration, 0.05);
  for (const auto& [text, value] : std::vector<std::pair<std::string, bool>>{
           {"true", true}, {"false", false}, {"1", true}, {"0", false}}) {
    set_param(c, "init.random", text);
    EXPECT_EQ(c.init.random, value) << text;
  }
  set_param(c, "controller.tau2_frame", "body");
  EXPECT_EQ(c.controller.tau2_frame, Tau2Frame::body);
  set_param(c, "target.mode", "on_approach");
  EXPECT_EQ(c.target.mode, TargetMode::on_approach);
  set_param(c, "sim.seed", "18446744073709551615");
  EXPECT_EQ(c.sim.seed, std::numeric_limits<std::uint64_t>::max());
  set_param(c, "sim.record_every", "3");
  EXPECT_EQ(c.sim.record_every, 3);
  for (const auto& [text, level] : std::vector<std::pair<std::string, Turbulence>>{
           {"none", Turbulence::none}, {" light", Turbulence::light}, {"moderate", Turbulence::moderate},
           {"severe ", Turbulence::severe}}) {
    set_param(c, "wind.turbulence", text);
    EXPECT_EQ(c.wind.turbulence, level) << text;
  }
  set_param(c, "wind.mean", "3, -1.5, 0");
  EXPECT_EQ(c.wind.mean, Vec3(3.0, -1.5, 0.0));
}

struct BadValue {
  std::string name, value, message;  // message: expected substring
};

void PrintTo(const BadValue& b, std::ostream* os) { *os << b.name << " = '" << b.value << "'"; }

class config_rejects : public ::testing::TestWithParam<BadValue> {};

TEST_P(config_rejects, MalformedValueWithAMessageNamingTheOption) {
  const BadValue& b = GetParam();
  Config c;
  const Config before = c;
  const std::string msg = error_of([&] { set_param(c, b.name, b.value); });
  ASSERT_FALSE(msg.empty()) << b.name << " accepted '" << b.value << "'";
  EXPECT_EQ(msg.rfind("--" + b.name + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find(b.message), std::string::npos) << msg;
  expect_same_parameters(c, before);  // nothing half-set
}

INSTANTIATE_TEST_SUITE_P(
    values, config_rejects,
    ::testing::Values(
        BadValue{"sim.dt", "abc", "--sim.dt: expected a number, got 'abc'"},
        BadValue{"sim.dt", "", "expected a number"},
        BadValue{"sim.dt", "0.1x", "expected a number, got '0.1x'"},
        BadValue{"sim.dt", "0.1 0.2", "expected a number"},
        BadValue{"sim.dt", "0x10", "expected a number"},
        BadValue{"sim.dt", "+-1", "expected a number"},
        BadValue{"sim.dt", "nan", "not a finite number"},
        BadValue{"sim.dt", "-inf", "not a finite number"},
        BadValue{"sim.dt", "infinity", "not a finite number"},
        BadValue{"sim.dt", "1e999", "not a finite number"},
        BadValue{"init.q", "1,2", "--init.q: expected 3 comma-separated numbers, got '1,2'"},
        BadValue{"init.q", "1,2,3,4", "expected 3 comma-separated numbers"},
        BadValue{"init.q", "1,,3", "expected 3 comma-separated numbers"},
        BadValue{"init.q", "1,nan,3", "not a finite number"},
        BadValue{"vehicle.drag", "a,b,c", "expected 3 comma-separated numbers"},
        BadValue{"init.random", "maybe", "expected true, false, 1 or 0"},
        BadValue{"init.random", "yes", "expected true, false, 1 or 0"},
        BadValue{"controller.tau2_frame", "up", "expected world or body"},
        BadValue{"target.mode", "sometimes", "expected fixed, on_approach or timed"},
        BadValue{"sim.seed", "-1", "expected a non-negative integer"},
        BadValue{"sim.seed", "18446744073709551616", "expected a non-negative integer"},
        BadValue{"sim.record_every", "2.5", "expected an integer"},
        BadValue{"sim.record_every", "+-5", "expected an integer"},
        BadValue{"sim.record_every", "2147483648", "expected an integer from -2147483648 to 2147483647"},
        BadValue{"sim.seed", "99999999999999999999", "expected a non-negative integer up to 18446744073709551615"},
        BadValue{"sim.dt", std::string("1\0x", 3), "expected a number, got '1\\x00x'"},
        BadValue{"controller.tau2_frame", "\x1b[31mup", "expected world or body, got '\\x1B[31mup'"},
        BadValue{"target.list", "1,2,3; 4,5", "item 2: expected 3 comma-separated numbers"},
        BadValue{"target.list", "1,2,3;", "item 2 is empty"},
        BadValue{"target.times", "1, x", "expected comma-separated numbers"},
        BadValue{"target.times", "1, inf", "not a finite number"},
        BadValue{"disturbance.impulses", "1:2,3", "item 1: force: expected 3 comma-separated numbers"},
        BadValue{"disturbance.impulses", "x:1,2,3", "expected a time"},
        BadValue{"disturbance.impulses", "1,2,3", "expected 't:fx,fy,fz'"},
        BadValue{"disturbance.impulses", "1:1,2,3:d", "expected a duration"},
        BadValue{"wind.turbulence", "moderat",
                 "--wind.turbulence: unknown turbulence level 'moderat' (valid: none, light, moderate, severe) "
                 "(did you mean 'moderate'?)"},
        BadValue{"wind.turbulence", "hurricane", "unknown turbulence level 'hurricane' (valid: none, light"},
        BadValue{"wind.mean", "1,2", "--wind.mean: expected 3 comma-separated numbers"}),
    [](const auto& tp) { return test_name(tp.param, tp.index); });

TEST(config_parse, UnknownNameIsAConfigErrorNamingIt) {
  Config c;
  EXPECT_EQ(error_of([&] { set_param(c, "sim.foo", "1"); }), "unknown parameter 'sim.foo'");
  EXPECT_EQ(error_of([&] { (void)get_param(c, "foo"); }), "unknown parameter 'foo'");
}

// ---------------------------------------------------------------------------------------------
// INI files
// ---------------------------------------------------------------------------------------------

// "Did you mean": the nearest valid name by case-insensitive edit distance (with transpositions),
// offered only when it is near enough to be a misspelling.
TEST(config_suggest, EditDistanceIsLevenshteinWithTranspositionsIgnoringCase) {
  EXPECT_EQ(text::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(text::edit_distance("gains.c2", "gains.C2"), 0u);
  EXPECT_EQ(text::edit_distance("sim.integrtaor", "sim.integrator"), 1u);  // one transposition
  EXPECT_EQ(text::edit_distance("", "abc"), 3u);
  EXPECT_EQ(text::nearest("gains.c2", param_names()), "gains.C2");
  EXPECT_EQ(text::nearest("sim.foo", param_names()), "");  // three edits from sim.tf: not offered
  EXPECT_EQ(text::nearest("gains.JR", param_names()), "vehicle.JR");  // the key in another section
}

TEST(config_suggest, UnknownParametersAndKeysNameTheNearestOne) {
  Config c;
  EXPECT_EQ(error_of([&] { set_param(c, "gains.c1", "1"); }),
            "unknown parameter 'gains.c1' (did you mean 'gains.C1'?)");
  TempDir dir;
  const fs::path f = dir.write("typo.ini", "[sim]\nintegrater = rkmk4\n");
  EXPECT_EQ(error_of([&] { load_ini(c, f); }),
            f.string() + ":2: unknown key 'sim.integrater' (did you mean 'sim.integrator'?)");
}

TEST(config_ini, ReportsFileAndLineOfAnUnknownKey) {
  TempDir dir;
  const fs::path f = dir.write("bad.ini", "# comment\n\n[sim]\ndt = 0.02\nfoo = 1\ntf = 3\n");
  Config c;
  EXPECT_EQ(error_of([&] { load_ini(c, f); }), f.string() + ":5: unknown key 'sim.foo'");
}

TEST(config_ini, ReportsFileAndLineOfABadValueWithTheSetterMessage) {
  TempDir dir;
  const fs::path f = dir.write("bad.ini", "[gains]\nC1 = 2\n\n; comment\n[sim]\ndt = abc\n");
  Config c;
  EXPECT_EQ(error_of([&] { load_ini(c, f); }),
            f.string() + ":6: --sim.dt: expected a number, got 'abc'");
}

TEST(config_ini, MissingFileSaysCannotOpen) {
  TempDir dir;
  Config c;
  const fs::path f = dir.path() / "missing.ini";
  EXPECT_EQ(error_of([&] { load_ini(c, f); }), f.string() + ": cannot open config file");
}

TEST(config_ini, KeyOutsideASectionIsAnErrorOnItsLine) {
  Config c;
  const std::string msg = error_of([&] { load_ini_text(c, "\ndt = 0.1\n", "f.ini"); });
  EXPECT_EQ(msg.rfind("f.ini:2: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("outside a section"), std::string::npos) << msg;
}

TEST(config_ini, UnknownSectionDuplicateKeyAndNonAssignmentAreErrorsOnTheirLines) {
  Config c;
  std::string msg = error_of([&] { load_ini_text(c, "[sim]\ndt = 1\n[simulation]\n", "f.ini"); });
  EXPECT_EQ(msg.rfind("f.ini:3: unknown section 'simulation'", 0), 0u) << msg;
  msg = error_of([&] { load_ini_text(c, "[sim]\ndt = 0.1\ntf = 5\ndt = 0.2\n", "f.ini"); });
  EXPECT_EQ(msg.rfind("f.ini:4: duplicate key 'sim.dt'", 0), 0u) << msg;
  msg = error_of([&] { load_ini_text(c, "[sim]\ndt 0.1\n", "f.ini"); });
  EXPECT_EQ(msg.rfind("f.ini:2: expected 'key = value'", 0), 0u) << msg;
}

TEST(config_ini, AcceptsCommentsBlankLinesCrLfAndTrailingComments) {
  Config c;
  load_ini_text(c,
                "# header\r\n; another\r\n\r\n  [ sim ]  \r\n  dt=0.02   # step\r\n\ttf = 7\r\n"
                "[target]\nlist = 1,2,3; 4,5,6  # two targets\n",
                "f.ini");
  EXPECT_EQ(c.sim.dt, 0.02);
  EXPECT_EQ(c.sim.tf, 7.0);
  EXPECT_EQ(c.target.list.size(), 2u);
  load_ini_text(c, "\xEF\xBB\xBF[sim]\ntf = 8\n", "bom.ini");  // a byte-order mark
  EXPECT_EQ(c.sim.tf, 8.0);
}

TEST(config_ini, LeavesTheConfigUnchangedWhenTheFileHasAnError) {
  Config c;
  const Config before = c;
  EXPECT_FALSE(error_of([&] { load_ini_text(c, "[sim]\ndt = 0.5\ntf = x\n", "f.ini"); }).empty());
  expect_same_parameters(c, before);
}

TEST(config_ini, OverridesOnlyTheKeysItSets) {
  Config c;
  c.gains.C1 = 3.0;
  load_ini_text(c, "[sim]\ntf = 5\n", "f.ini");
  EXPECT_EQ(c.sim.tf, 5.0);
  EXPECT_EQ(c.gains.C1, 3.0);
}

// ---------------------------------------------------------------------------------------------
// validate
// ---------------------------------------------------------------------------------------------

TEST(config_validate, AcceptsTheDefaultsAndEveryCatalogScenario) {
  EXPECT_NO_THROW(validate(Config{}));
  for (const auto& s : scenario_catalog()) {
    Config c;
    apply_scenario(c, s.name);
    EXPECT_NO_THROW(validate(c)) << s.name;
  }
}

struct Invalid {
  std::vector<std::pair<std::string, std::string>> set;  // parameters to set
  std::string message;                                     // expected prefix of the message
  std::string also = "";                                   // expected substring
};

void PrintTo(const Invalid& v, std::ostream* os) {
  for (const auto& [name, value] : v.set) *os << name << " = '" << value << "' ";
}

class config_validate_rejects : public ::testing::TestWithParam<Invalid> {};

TEST_P(config_validate_rejects, WithAMessageNamingTheOption) {
  const Invalid& v = GetParam();
  Config c;
  for (const auto& [name, value] : v.set) set_param(c, name, value);
  const std::string msg = error_of([&] { validate(c); });
  ASSERT_FALSE(msg.empty()) << "accepted";
  EXPECT_EQ(msg.rfind(v.message, 0), 0u) << msg;
  EXPECT_NE(msg.find(v.also), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    values, config_validate_rejects,
    ::testing::Values(
        Invalid{{{"sim.dt", "-0.1"}}, "--sim.dt: must be positive and finite, got -0.1"},
        Invalid{{{"sim.dt", "0"}}, "--sim.dt: must be positive and finite, got 0"},
        Invalid{{{"sim.tf", "0"}}, "--sim.tf: must be positive"},
        Invalid{{{"sim.tf", "1"}, {"sim.dt", "2"}}, "--sim.dt: must not exceed sim.tf"},
        Invalid{{{"sim.record_every", "0"}}, "--sim.record_every: must be at least 1"},
        Invalid{{{"sim.arrive_tol", "0"}}, "--sim.arrive_tol: must be positive"},
        Invalid{{{"sim.max_dist", "-5"}}, "--sim.max_dist: must be positive"},
        Invalid{{{"sim.integrator", "foo"}}, "--sim.integrator: unknown integrator 'foo'", "lie-euler"},
        Invalid{{{"controller.law", "pid"}}, "--controller.law: unknown control law 'pid'", "double-varp"},
        Invalid{{{"gains.l1", "0"}}, "--gains.l1: must be positive"},
        Invalid{{{"gains.l2", "-1"}}, "--gains.l2: must be positive"},
        Invalid{{{"gains.C1", "-1"}}, "--gains.C1: must be positive"},
        Invalid{{{"gains.C2", "-1"}}, "--gains.C2: must be positive"},
        Invalid{{{"gains.Ceta", "-1"}}, "--gains.Ceta: must be positive"},
        Invalid{{{"gains.mu", "-0.5"}}, "--gains.mu: must be positive"},
        // At 0 a channel is lost and the flight never settles: refused, as negative values are.
        Invalid{{{"gains.C1", "0"}}, "--gains.C1: must be positive and finite, got 0"},
        Invalid{{{"gains.C2", "0"}}, "--gains.C2: must be positive and finite, got 0"},
        Invalid{{{"gains.Ceta", "0"}}, "--gains.Ceta: must be positive and finite, got 0"},
        Invalid{{{"gains.mu", "0"}}, "--gains.mu: must be positive and finite, got 0"},
        Invalid{{{"gains.se3_kx", "0"}}, "--gains.se3_kx: must be positive and finite, got 0"},
        Invalid{{{"gains.se3_kW", "0"}}, "--gains.se3_kW: must be positive and finite, got 0"},
        Invalid{{{"gains.kv", "-1"}}, "--gains.kv: must be non-negative"},
        Invalid{{{"vehicle.mass", "-1"}}, "--vehicle.mass: must be positive"},
        Invalid{{{"vehicle.Jx", "0"}}, "--vehicle.Jx: must be positive"},
        Invalid{{{"vehicle.Jz", "0"}}, "--vehicle.Jz: must be positive"},
        Invalid{{{"vehicle.b", "0"}}, "--vehicle.b: must be positive"},
        Invalid{{{"vehicle.gamma", "0"}}, "--vehicle.gamma: must be positive"},
        Invalid{{{"vehicle.r", "0"}}, "--vehicle.r: must be positive"},
        Invalid{{{"vehicle.g", "0"}}, "--vehicle.g: must be positive"},
        Invalid{{{"vehicle.JR", "-1e-6"}}, "--vehicle.JR: must be non-negative"},
        Invalid{{{"vehicle.drag", "0.1,-0.1,0"}}, "--vehicle.drag: components must be non-negative"},
        Invalid{{{"vehicle.w_min", "-1"}}, "--vehicle.w_min: must be non-negative"},
        Invalid{{{"vehicle.w_max", "50"}}, "--vehicle.w_max: must be finite and exceed vehicle.w_min"},
        Invalid{{{"vehicle.w_max", "300"}},
                "--vehicle.w_max: the band [w_min, w_max]", "excludes the hover speed 319.2 rad/s"},
        Invalid{{{"vehicle.w_min", "330"}},
                "--vehicle.w_min: the band [w_min, w_max]", "excludes the hover speed 319.2 rad/s"},
        Invalid{{{"target.radius", "0"}}, "--target.radius: must be positive"},
        Invalid{{{"target.gap_min", "0"}}, "--target.gap_min: must be positive"},
        Invalid{{{"target.gap_min", "5"}, {"target.gap_max", "4"}}, "--target.gap_max: must be finite and at least"},
        Invalid{{{"target.times", "5, 3"}}, "--target.times: must be positive, finite and non-decreasing"},
        Invalid{{{"target.times", "0, 3"}}, "--target.times: must be positive"},
        Invalid{{{"disturbance.duration", "-0.01"}}, "--disturbance.duration: must be non-negative"},
        Invalid{{{"disturbance.impulses", "-1:1,2,3"}}, "--disturbance.impulses: impulse 1: time must be non-negative"},
        Invalid{{{"disturbance.impulses", "1:1,2,3:-1"}}, "--disturbance.impulses: impulse 1: duration"},
        Invalid{{{"init.tilt_max_deg", "90"}}, "--init.tilt_max_deg: must be in [0, 90)"},
        Invalid{{{"init.tilt_max_deg", "-1"}}, "--init.tilt_max_deg: must be in [0, 90)"},
        Invalid{{{"init.omega_max", "-1"}}, "--init.omega_max: must be non-negative"},
        Invalid{{{"init.yaw_max_deg", "181"}}, "--init.yaw_max_deg: must be in [0, 180]"},
        Invalid{{{"sim.rtol", "0"}}, "--sim.rtol: must be positive"},
        Invalid{{{"sim.atol", "-1e-9"}}, "--sim.atol: must be positive"},
        Invalid{{{"sim.dt_max", "0"}}, "--sim.dt_max: must be positive"},
        Invalid{{{"sim.dt_min", "1"}, {"sim.dt_max", "0.5"}}, "--sim.dt_min: must not exceed sim.dt_max"},
        Invalid{{{"sim.psi_max", "3.2"}}, "--sim.psi_max: must be in (0, pi)"},
        Invalid{{{"init.v_max", "-1"}}, "--init.v_max: must be non-negative"},
        // The sampled controller (docs/sampled-data.md).
        Invalid{{{"controller.rate", "-100"}}, "--controller.rate: must be non-negative and finite, got -100"},
        Invalid{{{"controller.rate", "100"}, {"controller.delay", "-0.01"}},
                "--controller.delay: must be non-negative and finite, got -0.01"},
        Invalid{{{"controller.delay", "0.01"}}, "--controller.delay: needs a sampled controller",
                "--controller.rate"},
        Invalid{{{"controller.rate", "100"}, {"controller.delay", "2000"}}, "--controller.delay: 2000 s is",
                "commands in flight"},
        // The queue holds delay * rate commands: at most 1e4 (100 s at 100 Hz).
        Invalid{{{"controller.rate", "100"}, {"controller.delay", "150"}},
                "--controller.delay: 150 s is 1.5e+04 sampling periods at --controller.rate = 100 Hz",
                "more than 1e+04 commands in flight"},
        Invalid{{{"sensor.position_sigma", "0.01"}}, "--sensor.position_sigma: sensor noise acts on the samples",
                "--controller.rate"},
        Invalid{{{"sensor.rate_sigma", "0.1"}}, "--sensor.rate_sigma: sensor noise acts on the samples"},
        Invalid{{{"sensor.attitude_sigma", "-0.1"}}, "--sensor.attitude_sigma: must be non-negative"},
        // Above 1 / sim.dt a fixed-step scheme would cut every step: refused, with the step to use.
        Invalid{{{"controller.rate", "250"}}, "--controller.rate: 250 Hz is above 1 / sim.dt = 100 Hz",
                "lower --sim.dt to at most 1 / rate = 0.004 s"},
        Invalid{{{"controller.rate", "101"}, {"sim.integrator", "rkmk4"}}, "--controller.rate: 101 Hz is above",
                "fixed-step scheme rkmk4"},
        Invalid{{{"controller.rate", "1e12"}, {"sim.integrator", "rkmk45"}}, "--controller.rate: 1e+12 Hz over",
                "samples, more than"},
        // The low-altitude Dryden model holds from 10 to 1000 ft.
        Invalid{{{"wind.altitude", "3"}}, "--wind.altitude: must be in [3.048, 304.8], got 3"},
        Invalid{{{"wind.altitude", "400"}}, "--wind.altitude: must be in [3.048, 304.8], got 400"},
        Invalid{{{"wind.speed_floor", "0"}}, "--wind.speed_floor: must be in [0.01, inf), got 0"},
        // Below 1 cm/s the time scales L / V of calm air run to hours.
        Invalid{{{"wind.speed_floor", "0.005"}}, "--wind.speed_floor: must be in [0.01, inf), got 0.005"},
        Invalid{{{"wind.grid_dt", "-0.01"}}, "--wind.grid_dt: must be positive"},
        // The grid resolves the shortest time scale: L_w = wind.altitude = 10 m at V = 1 m/s is
        // 10 s, a grid of at most 1 s; a mean wind of 20 m/s shortens it to 0.5 s, 0.05 s.
        Invalid{{{"wind.turbulence", "light"}, {"wind.grid_dt", "1.5"}},
                "--wind.grid_dt: 1.5 s does not resolve the shortest turbulence time scale T_min = "
                "min(L_u, L_v, L_w) / V = 10 m / 1 m/s = 10 s",
                "use at most T_min / 10 = 1 s"},
        Invalid{{{"wind.turbulence", "severe"}, {"wind.mean", "20,0,0"}, {"wind.grid_dt", "0.06"}},
                "--wind.grid_dt: 0.06 s does not resolve", "= 10 m / 20 m/s = 0.5 s"},
        Invalid{{{"wind.turbulence", "moderate"}, {"wind.speed_floor", "0.01"}, {"wind.altitude", "3.048"},
                 {"wind.grid_dt", "0.04"}, {"wind.mean", "0,0,100"}},
                "--wind.grid_dt: 0.04 s does not resolve", "use at most T_min / 10 = 0.003048 s"},
        Invalid{{{"wind.turbulence", "severe"}, {"sim.tf", "1e6"}, {"wind.grid_dt", "0.01"}},
                "--wind.grid_dt, --sim.tf: the turbulence realisation would hold", "1e+08 samples"}),
    [](const auto& tp) { return test_name(tp.param, tp.index); });

// Adaptive schemes step onto the samples whatever the rate (sim.dt is only their first step); a
// fixed-step scheme takes at most one sample per step, and a rate of exactly 1 / sim.dt is its
// fastest.
TEST(config_validate, AcceptsAnyRateForAdaptiveSchemesAndOneSamplePerStepForFixedStepOnes) {
  Config c;
  c.controller.delay = 0.123;
  c.sensor.position_sigma = 0.01;
  for (const auto& scheme : scheme_table()) {
    c.sim.integrator = scheme.name;
    c.controller.rate = 1.0 / c.sim.dt;
    EXPECT_NO_THROW(validate(c)) << scheme.name;
    c.controller.rate = 1e4;
    if (scheme.adaptive)
      EXPECT_NO_THROW(validate(c)) << scheme.name;
    else
      EXPECT_EQ(error_of([&] { validate(c); }).rfind("--controller.rate: 10000 Hz is above", 0), 0u) << scheme.name;
  }
}

TEST(config_validate, RejectsNonFiniteValuesSetDirectly) {
  Config c;
  c.sim.dt = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of([&] { validate(c); }).rfind("--sim.dt: must be positive and finite, got nan", 0), 0u);
  c = Config{};
  c.init.q.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(error_of([&] { validate(c); }).rfind("--init.q: must be finite", 0), 0u);
}


/// The row checks the value parsers cannot fail (they read only finite numbers): values set from
/// code, one per row of that kind.
constexpr double kInf = std::numeric_limits<double>::infinity();

const std::map<std::string, std::function<void(Config&)>>& finite_only_from_code() {
  static const std::map<std::string, std::function<void(Config&)>> m{
      {"init.q", [](Config& c) { c.init.q.y() = kInf; }},
      {"init.v", [](Config& c) { c.init.v.z() = -kInf; }},
      {"init.rotvec", [](Config& c) { c.init.rotvec.x() = kInf; }},
      {"init.omega", [](Config& c) { c.init.omega.x() = std::nan(""); }},
      {"target.q", [](Config& c) { c.target.q.x() = kInf; }},
      {"target.list", [](Config& c) { c.target.list = {Vec3(1, 2, 3), Vec3(0, kInf, 0)}; }},
      {"wind.mean", [](Config& c) { c.wind.mean.z() = kInf; }},
  };
  return m;
}

/// Ways to make row p's value bad: NaN for a number, texts its parser accepts but no range should,
/// the code-only values above.
std::vector<std::function<void(Config&)>> bad_values(const ParamSpec& p) {
  std::vector<std::function<void(Config&)>> out;
  if (p.number) out.push_back([&p](Config& c) { *p.number(c) = std::nan(""); });
  const std::map<ParamType, std::vector<std::string>> texts{
      {ParamType::integer, {"-1", "0"}},        {ParamType::vec3, {"0,-1,0"}},
      {ParamType::number_list, {"5, 3", "0"}}, {ParamType::impulse_list, {"-1:1,2,3", "1:1,2,3:-1"}},
      {ParamType::sphere_list, {"5,0,0,-1", "5,0,0,1,-1,1", "5,0,0,1,1,0"}},
      {ParamType::vec3_list, {"4,0,0"}},  // attitude.forbidden: an angle above pi
      {ParamType::text, {"nope"}},              {ParamType::choice, {"nope"}}};
  if (const auto it = texts.find(p.type); it != texts.end())
    for (const auto& t : it->second)
      out.push_back([&p, t](Config& c) {
        try {
          p.set(c, t);
        } catch (const ConfigError&) {  // not a value of this row: leaves the default
        }
      });
  if (const auto it = finite_only_from_code().find(p.name); it != finite_only_from_code().end())
    out.push_back(it->second);
  return out;
}

TEST(config_validate, EveryRowCheckRejectsABadValueWithAMessageNamingItsRow) {
  std::size_t checked = 0;
  for (const auto& p : param_table()) {
    if (!p.check) continue;
    ++checked;
    const std::string prefix = "--" + p.name + ": ";
    EXPECT_NO_THROW(p.check(Config{})) << p.name << ": the default is valid";
    bool rejected = false;
    for (const auto& make_bad : bad_values(p)) {
      Config c;
      make_bad(c);
      const std::string own = error_of([&] { p.check(c); });
      if (own.empty()) continue;
      rejected = true;
      EXPECT_EQ(own.rfind(prefix, 0), 0u) << own;
      EXPECT_EQ(error_of([&] { validate(c); }), own) << p.name << ": validate reports the row's message";
    }
    EXPECT_TRUE(rejected) << p.name << ": no bad value found for its check";
  }
  EXPECT_GT(checked, 60u);
  for (const auto& [name, make_bad] : finite_only_from_code()) EXPECT_TRUE(find_param(name)->check) << name;
}

TEST(config_validate, EveryNumberIsCheckedByItsRowOrACrossCheckNamingIt) {
  for (const auto& p : param_table()) {
    if (!p.number) continue;
    Config c;
    *p.number(c) = std::nan("");
    const std::string msg = error_of([&] { validate(c); });
    EXPECT_EQ(msg.rfind("--" + p.name + ": ", 0), 0u) << p.name << ": " << msg;
  }
}

/// A violation of each cross check (every value valid on its own).
const std::map<std::string, std::vector<std::pair<std::string, std::string>>>& cross_violations() {
  static const std::map<std::string, std::vector<std::pair<std::string, std::string>>> m{
      {"vehicle.w_max > vehicle.w_min", {{"vehicle.w_min", "60"}, {"vehicle.w_max", "50"}}},
      {"the hover speed within [vehicle.w_min, vehicle.w_max]", {{"vehicle.mass", "4"}}},
      {"target.gap_max >= target.gap_min", {{"target.gap_min", "5"}, {"target.gap_max", "4"}}},
      {"disturbance.random_t_max >= disturbance.random_t_min",
       {{"disturbance.random_t_min", "5"}, {"disturbance.random_t_max", "4"}}},
      {"sim.dt <= sim.tf", {{"sim.tf", "1"}, {"sim.dt", "2"}}},
      {"sim.dt_min <= sim.dt_max", {{"sim.dt_min", "1"}, {"sim.dt_max", "0.5"}}},
      {"at most 1e12 steps of sim.dt (sim.dt_max for adaptive schemes) in sim.tf",
       {{"sim.tf", "1e13"}, {"sim.dt", "1"}}},
      {"controller.delay needs controller.rate > 0, at most 1e4 periods", {{"controller.delay", "0.02"}}},
      {"sensor noise needs controller.rate > 0", {{"sensor.velocity_sigma", "0.1"}}},
      {"controller.rate <= 1 / sim.dt for fixed-step schemes; at most 1e12 samples in sim.tf",
       {{"controller.rate", "1000"}}},
      {"at most 1e7 turbulence samples of wind.grid_dt in sim.tf + 1 s",
       {{"wind.turbulence", "light"}, {"sim.tf", "1e6"}, {"wind.grid_dt", "0.01"}}},
      {"wind.grid_dt <= min(L_u, L_v, L_w) / V / 10 with turbulence",
       {{"wind.turbulence", "light"}, {"wind.grid_dt", "2"}}},
      {"every forbidden attitude's push at level within sim.arrive_tol / 2 (equivalent metres)",
       {{"attitude.forbidden", "0.5,0,0"}}},
      {"init.q, target.q and every target.list point outside every obstacle (clearance > 0)",
       {{"obstacles.spheres", "0.2,0,0,0.1"}}},
      {"obstacles.random_radius_max >= obstacles.random_radius_min; every random sphere leaves init.q at "
       "least obstacles.random_start_keep_out, the targets at least obstacles.random_keep_out and each other at "
       "least obstacles.random_separation",
       {{"target.q", "4,0,0"}, {"obstacles.random_count", "1"}, {"obstacles.random_radius_max", "0.1"}}},
  };
  return m;
}

TEST(config_validate, EveryCrossCheckRejectsItsViolationNamingOneOfItsOptions) {
  ASSERT_FALSE(cross_checks().empty());
  for (const auto& x : cross_checks()) {
    const auto it = cross_violations().find(x.name);
    ASSERT_NE(it, cross_violations().end()) << "no violation written for the cross check '" << x.name << "'";
    Config c;
    for (const auto& [name, value] : it->second) {
      set_param(c, name, value);
      EXPECT_NE(std::find(x.options.begin(), x.options.end(), name), x.options.end())
          << x.name << " does not relate " << name;
    }
    for (const auto& p : param_table()) {
      if (!p.check) continue;
      EXPECT_NO_THROW(p.check(c)) << x.name << ": every value is valid on its own (" << p.name << ")";
    }
    EXPECT_NO_THROW(x.check(Config{})) << x.name << ": the defaults satisfy it";
    const std::string msg = error_of([&] { x.check(c); });
    ASSERT_FALSE(msg.empty()) << x.name << ": accepted its violation";
    const bool names_one = std::any_of(x.options.begin(), x.options.end(), [&](const std::string& o) {
      return msg.rfind("--" + o + ":", 0) == 0 || msg.rfind("--" + o + ",", 0) == 0;
    });
    EXPECT_TRUE(names_one) << x.name << ": " << msg;
    EXPECT_EQ(error_of([&] { validate(c); }), msg) << x.name;
  }
}

TEST(config_table, SearchBoundsArePositiveIntervalsHoldingTheDefaultAndValidForTheRow) {
  const Config defaults;
  std::size_t with_bounds = 0;
  for (const auto& p : param_table()) {
    if (!p.search_bounds) continue;
    ++with_bounds;
    const auto [lo, hi] = *p.search_bounds;
    ASSERT_TRUE(p.number) << p.name << ": a search varies a number";
    EXPECT_GT(lo, 0.0) << p.name << ": a positive scale (searched in log space)";
    EXPECT_LT(lo, hi) << p.name;
    Config c = defaults;
    const double x0 = *p.number(c);
    EXPECT_TRUE(x0 >= lo && x0 <= hi) << p.name << ": the default " << x0 << " outside [" << lo << ", " << hi
                                      << "]";
    for (const double x : {lo, hi}) {
      *p.number(c) = x;
      EXPECT_NO_THROW(validate(c)) << p.name << " = " << x;
    }
  }
  for (const char* gain : {"gains.C1", "gains.l1", "gains.C2", "gains.l2", "gains.Ceta", "gains.mu"})
    EXPECT_TRUE(find_param(gain)->search_bounds) << gain << ": a gain of double-varp has default bounds";
  EXPECT_GE(with_bounds, 6u);
}

}  // namespace
}  // namespace varp
