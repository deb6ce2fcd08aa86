// Reading back varp outputs (studies/engine/read_output.hpp): JSON flattened to dotted keys with
// the values as written, malformed JSON refused with the line, and the command that wrote a
// directory read from each form of manifest varp writes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "varp/studies/engine/read_output.hpp"

namespace varp {
namespace {

namespace fs = std::filesystem;
using engine::JsonEntry;
using Kind = JsonEntry::Kind;

std::string error_of(const std::string& text) {
  try {
    engine::read_flat_json(text, "f.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(read_output, FlattensNestedObjectsAndKeepsValuesAsWritten) {
  const auto e = engine::read_flat_json(
      "{\n  \"a\": 1.50e-3,\n  \"s\": \"x\\\"y\\u00e9\\n\",\n  \"o\": {\"p\": {\"q\": -0}, \"r\": null},\n"
      "  \"v\": [\n    1,\n    [2, \"a b\"]\n  ],\n  \"t\": true, \"empty\": {}\n}\n",
      "f.json");
  ASSERT_EQ(e.size(), 6u);
  EXPECT_EQ(e[0].key, "a");
  EXPECT_EQ(e[0].text, "1.50e-3");
  EXPECT_EQ(e[0].kind, Kind::number);
  EXPECT_EQ(e[1].text, "x\"y\xc3\xa9\n");
  EXPECT_EQ(e[1].kind, Kind::string);
  EXPECT_EQ(e[2].key, "o.p.q");
  EXPECT_EQ(e[2].text, "-0");
  EXPECT_EQ(e[3].key, "o.r");
  EXPECT_EQ(e[3].kind, Kind::literal);
  EXPECT_EQ(e[4].key, "v");
  EXPECT_EQ(e[4].text, "[1, [2, \"a b\"]]");
  EXPECT_EQ(e[4].kind, Kind::array);
  EXPECT_EQ(e[5].text, "true");
}

TEST(read_output, RefusesMalformedJsonNamingTheLine) {
  EXPECT_EQ(error_of("{\n\"a\": 1,\n\"b\": 01\n}"), "f.json:3: expected ',' or '}' after the value of 'b'");
  EXPECT_EQ(error_of("{\"a\": 1,}"), "f.json:1: expected a key in double quotes");
  EXPECT_EQ(error_of("{\"a\": tru}"), "f.json:1: expected a value for 'a'");
  EXPECT_EQ(error_of("{\"a\": \"x}"), "f.json:1: unterminated string");
  EXPECT_EQ(error_of("[1]"), "f.json:1: expected a JSON object ('{')");
  EXPECT_EQ(error_of("{} {}"), "f.json:1: unexpected text after the object");
  EXPECT_EQ(error_of("{\"a\": 1.}"), "f.json:1: malformed number");
  EXPECT_EQ(error_of("{\"a\": [1 2]}"), "f.json:1: expected ',' or ']' in an array");
}

class read_output_dir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("varp_read_output-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string owner(const std::string& manifest) const {
    std::ofstream(dir_ / "manifest.json") << manifest;
    return engine::read_manifest_owner(dir_);
  }
  fs::path dir_;
};

// The three forms: a subcommand's name, the convergence study's "study" beside its whole command
// line, and `varp reproduce`'s paper/ manifest, whose "command" is the command line.
TEST_F(read_output_dir, ReadsTheCommandOfEveryFormOfManifest) {
  EXPECT_EQ(engine::read_manifest_owner(dir_), "");
  EXPECT_EQ(owner("{\"command\": \"montecarlo\", \"parameters\": {\"command\": \"x\"}}"), "montecarlo");
  EXPECT_EQ(owner("{\"study\": \"converge\", \"command\": \"varp converge --out d\"}"), "converge");
  EXPECT_EQ(owner("{\"command\": \"build/release/bin/varp reproduce --out results\"}"), "reproduce");
  EXPECT_EQ(owner("{\"command\": \"'/my tools/varp' reproduce --out 'a b'\"}"), "reproduce");
  EXPECT_EQ(owner("{\"tool\": \"varp\"}"), "");
  EXPECT_THROW(owner("{\"command\": "), std::runtime_error);
}

}  // namespace
}  // namespace varp
