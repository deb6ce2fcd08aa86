// Reading back what a varp output holds: the JSON files varp writes (summary.json, manifest.json)
// as flat key/value lists, and the command that wrote a directory (its manifest). For the commands
// that work on outputs (`varp plot`, `varp diff`) and for --out, which must not replace another
// command's results.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace varp::engine {

/// One value of a JSON document, flattened: the keys of nested objects joined by '.'
/// ("stats.steps"), a string unescaped, a number, true, false or null as written in the file, an
/// array as its JSON text on one line ("[0, 0, 0]").
struct JsonEntry {
  enum class Kind { string, number, literal, array };
  std::string key;
  std::string text;
  Kind kind = Kind::literal;
};

/// The entries of the JSON object `text`, in the file's order; an empty object gives none. Throws
/// std::runtime_error("SOURCE:LINE: <what is wrong>") if text is not one JSON object.
std::vector<JsonEntry> read_flat_json(std::string_view text, const std::string& source);

/// read_flat_json of a file. Throws std::runtime_error("cannot read 'FILE'") if it cannot be read.
std::vector<JsonEntry> read_flat_json_file(const std::filesystem::path& file);

/// The subcommand that wrote the varp output `dir`, from its manifest.json: "study" where the
/// manifest has one (the convergence study, whose "command" is its whole command line), else
/// "command": a subcommand's name, or the command line of `varp reproduce`'s paper/ manifest,
/// of which the subcommand (the second word) is returned. "" if dir has no manifest.json or the
/// manifest names no command. Throws std::runtime_error naming the file if it is not JSON.
std::string read_manifest_owner(const std::filesystem::path& dir);

}  // namespace varp::engine
