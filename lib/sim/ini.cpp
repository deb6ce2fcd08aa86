#include "varp/sim/ini.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "varp/sim/catalog.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/suggest.hpp"
#include "varp/sim/text.hpp"
#include "varp/version.hpp"

namespace varp {

namespace {
using text::trim;
std::string squote(std::string_view s) { return text::quoted(s); }
std::string joined(const std::vector<std::string>& v) { return text::join(v); }
/// The pieces of s between separators, untrimmed ("a,,b" -> a, "", b).
std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t k = s.find(sep, start);
    parts.push_back(s.substr(start, k == std::string_view::npos ? std::string_view::npos : k - start));
    if (k == std::string_view::npos) return parts;
    start = k + 1;
  }
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// INI files
// ---------------------------------------------------------------------------------------------

namespace {

constexpr std::string_view kScenarioComment = "# scenario:";

std::vector<std::string> section_names() {
  std::vector<std::string> s;
  for (const auto& p : param_table()) {
    const std::string sec = p.section();
    if (std::find(s.begin(), s.end(), sec) == s.end()) s.push_back(sec);
  }
  return s;
}

}  // namespace

void load_ini_text(Config& cfg, std::string_view text, const std::string& source) {
  Config c = cfg;
  const std::vector<std::string> sections = section_names();
  std::string section;
  std::map<std::string, int> first_line;
  int lineno = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte-order mark
  for (const std::string_view raw : split(text, '\n')) {
    ++lineno;
    std::string_view line = trim(raw);
    if (section.empty() && line.substr(0, kScenarioComment.size()) == kScenarioComment) {
      // The scenario a run came from (to_ini's header): its name only, so that a replay reports it.
      const std::string name(trim(line.substr(kScenarioComment.size())));
      // "(none)" (a run from no scenario) or a name the catalog no longer has: no name, rather
      // than the name of a layer underneath that the file's parameters have overridden.
      const std::vector<std::string> known = scenario_names();
      c.scenario = std::find(known.begin(), known.end(), name) != known.end() ? name : std::string();
      continue;
    }
    if (line.empty() || line.front() == '#' || line.front() == ';') continue;
    const std::string where = source + ":" + std::to_string(lineno) + ": ";
    if (line.front() == '[') {
      if (line.back() != ']') throw ConfigError(where + "expected '[section]', got " + squote(line));
      const std::string name(trim(line.substr(1, line.size() - 2)));
      if (std::find(sections.begin(), sections.end(), name) == sections.end())
        throw ConfigError(where + "unknown section " + squote(name) + " (valid: " + joined(sections) + ")");
      section = name;
      continue;
    }
    // A '#' never occurs in a value: everything after it is a comment.
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = trim(line.substr(0, hash));
    const auto eq = line.find('=');
    if (eq == std::string_view::npos)
      throw ConfigError(where + "expected 'key = value', got " + squote(line));
    const std::string key(trim(line.substr(0, eq)));
    const std::string value(trim(line.substr(eq + 1)));
    if (key.empty()) throw ConfigError(where + "missing key before '=' in " + squote(line));
    if (section.empty())
      throw ConfigError(where + "key " + squote(key) +
                        " outside a section (put it under a [section] header, e.g. [sim])");
    const std::string full = section + "." + key;
    const ParamSpec* p = find_param(full);
    if (!p) throw ConfigError(where + "unknown key " + squote(full) + text::did_you_mean(full, param_names()));
    if (const auto it = first_line.find(full); it != first_line.end())
      throw ConfigError(where + "duplicate key " + squote(full) + " (first set on line " +
                        std::to_string(it->second) + ")");
    first_line.emplace(full, lineno);
    try {
      p->set(c, value);
    } catch (const ConfigError& e) {
      throw ConfigError(where + e.what());
    }
  }
  cfg = std::move(c);
}

void load_ini(Config& cfg, const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw ConfigError(file.string() + ": cannot open config file (it is a directory)");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file.string() + ": cannot open config file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ConfigError(file.string() + ": cannot read config file");
  load_ini_text(cfg, ss.str(), file.string());
}

std::string ini_parameters(const Config& cfg, const std::function<bool(const ParamSpec&)>& include) {
  std::string out, section;
  for (const auto& p : param_table()) {
    if (!include(p)) continue;
    if (p.section() != section) {
      section = p.section();
      out += "\n[" + section + "]\n";
    }
    out += "# " + p.doc + "\n";
    const std::string value = p.get(cfg);
    out += p.key() + (value.empty() ? " =\n" : " = " + value + "\n");
  }
  return out;
}

std::string to_ini(const Config& cfg) {
  std::string out;
  out += "# varp configuration (varp " VARP_VERSION "): every parameter; use with --config FILE.\n";
  out += std::string(kScenarioComment) + " " + (cfg.scenario.empty() ? std::string("(none)") : cfg.scenario) + "\n";
  return out + ini_parameters(cfg, [](const ParamSpec&) { return true; });
}

}  // namespace varp
