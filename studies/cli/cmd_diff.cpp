// `varp diff A B`: what differs between two varp outputs, side by side: their configurations
// (config.ini, read into a Config and compared parameter by parameter through the registry, so a
// value spelt differently but equal is equal) and their summaries (summary.json, flattened,
// numbers compared by value and shown as written). Exit status as diff(1): 0 no differences,
// 1 differences, 2 trouble (a directory or file that cannot be read).

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "varp/sim/config.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/cli/command.hpp"
#include "varp/studies/cli/commands.hpp"
#include "varp/studies/engine/read_output.hpp"

namespace varp::cli {

namespace fs = std::filesystem;

namespace {

constexpr int kSame = 0, kDifferent = 1;

/// One row of the table: a key and its value in A and in B (nullopt: absent there).
struct DiffRow {
  std::string key;
  std::optional<std::string> a, b;
};

/// A group of rows under a title, with a note when the file is missing in one of the runs.
struct DiffGroup {
  std::string title;
  std::string note;  // "" or "only A has config.ini"
  std::vector<DiffRow> rows;
  bool differs() const { return !note.empty() || !rows.empty(); }
};

bool has_file(const fs::path& file) {
  std::error_code ec;
  return fs::is_regular_file(file, ec);
}

/// "only A has FILE" when exactly one of the runs has it, else "".
std::string missing_note(const std::string& file, bool in_a, bool in_b) {
  if (in_a == in_b) return {};
  return std::string("only ") + (in_a ? "A" : "B") + " has " + file + " (" + (in_a ? "B" : "A") +
         " has none)";
}

Config read_config(const fs::path& file) {
  Config c;
  load_ini(c, file);
  return c;
}

/// The parameters (and the scenario) whose canonical values differ.
std::vector<DiffRow> config_rows(const Config& a, const Config& b) {
  std::vector<DiffRow> rows;
  if (a.scenario != b.scenario) rows.push_back({"scenario", a.scenario, b.scenario});
  for (const auto& p : param_table())
    if (const std::string va = p.get(a), vb = p.get(b); va != vb) rows.push_back({p.name, va, vb});
  return rows;
}

DiffGroup config_group(const fs::path& a, const fs::path& b) {
  DiffGroup g{"configuration (config.ini)", {}, {}};
  const bool in_a = has_file(a / "config.ini"), in_b = has_file(b / "config.ini");
  g.note = missing_note("config.ini", in_a, in_b);
  if (in_a && in_b) g.rows = config_rows(read_config(a / "config.ini"), read_config(b / "config.ini"));
  return g;
}

/// Two JSON values are equal if both are numbers of the same value (1e-3 and 0.001), else if
/// they are of one kind and read the same.
bool same_value(const engine::JsonEntry& x, const engine::JsonEntry& y) {
  using Kind = engine::JsonEntry::Kind;
  if (x.kind == Kind::number && y.kind == Kind::number)
    return std::strtod(x.text.c_str(), nullptr) == std::strtod(y.text.c_str(), nullptr);
  return x.kind == y.kind && x.text == y.text;
}

/// The keys of the two summaries whose values differ or that only one has: A's order, then B's
/// own keys.
/// Entries that differ between any two runs of the same work (optimize's timing.wall_s, ...):
/// not compared, or no two runs would ever be the same.
bool run_dependent(const std::string& key) { return key.rfind("timing.", 0) == 0; }

std::vector<DiffRow> summary_rows(const std::vector<engine::JsonEntry>& a,
                                  const std::vector<engine::JsonEntry>& b) {
  std::map<std::string, const engine::JsonEntry*> in_b;
  for (const auto& e : b) in_b.emplace(e.key, &e);
  std::map<std::string, bool> in_a;
  std::vector<DiffRow> rows;
  for (const auto& e : a) {
    in_a.emplace(e.key, true);
    if (run_dependent(e.key)) continue;
    const auto it = in_b.find(e.key);
    if (it == in_b.end()) rows.push_back({e.key, e.text, std::nullopt});
    else if (!same_value(e, *it->second)) rows.push_back({e.key, e.text, it->second->text});
  }
  for (const auto& e : b)
    if (!in_a.count(e.key) && !run_dependent(e.key)) rows.push_back({e.key, std::nullopt, e.text});
  return rows;
}

DiffGroup summary_group(const fs::path& a, const fs::path& b) {
  DiffGroup g{"summary (summary.json)", {}, {}};
  const bool in_a = has_file(a / "summary.json"), in_b = has_file(b / "summary.json");
  g.note = missing_note("summary.json", in_a, in_b);
  if (in_a && in_b)
    g.rows = summary_rows(engine::read_flat_json_file(a / "summary.json"),
                          engine::read_flat_json_file(b / "summary.json"));
  return g;
}

/// The command that wrote each run (manifest.json), when they differ: shown first, since it
/// explains the rest.
DiffGroup run_group(const fs::path& a, const fs::path& b) {
  DiffGroup g{"run (manifest.json)", {}, {}};
  const std::string oa = engine::read_manifest_owner(a), ob = engine::read_manifest_owner(b);
  if (oa != ob)
    g.rows.push_back({"command", oa.empty() ? std::nullopt : std::optional(oa),
                      ob.empty() ? std::nullopt : std::optional(ob)});
  return g;
}

std::string shown(const std::optional<std::string>& v) {
  if (!v) return "(absent)";
  return v->empty() ? "(empty)" : *v;
}

void pad(std::ostream& os, const std::string& s, std::size_t width) {
  os << s << std::string(width > s.size() ? width - s.size() : 0, ' ');
}

/// The table: a header `key  A  B` (the directories), then each group that differs with its rows.
void print_table(std::ostream& os, const fs::path& a, const fs::path& b,
                 const std::vector<DiffGroup>& groups) {
  std::size_t wk = 3, wa = a.string().size();
  for (const auto& g : groups)
    for (const auto& r : g.rows) {
      wk = std::max(wk, r.key.size() + 2);
      wa = std::max(wa, shown(r.a).size());
    }
  pad(os, "key", wk + 2);
  pad(os, a.string(), wa + 2);
  os << b.string() << '\n';
  for (const auto& g : groups) {
    if (!g.differs()) continue;
    os << g.title << (g.note.empty() ? "" : ": " + g.note) << '\n';
    for (const auto& r : g.rows) {
      pad(os, "  " + r.key, wk + 2);
      pad(os, shown(r.a), wa + 2);
      os << shown(r.b) << '\n';
    }
  }
}

/// A run's directory: it must exist and hold config.ini or summary.json.
void check_run(const fs::path& dir, const char* which) {
  std::error_code ec;
  const std::string name = std::string(which) + " " + text::quoted(dir.string());
  if (!fs::is_directory(dir, ec))
    throw ConfigError(name + (fs::exists(dir, ec) ? " is not a directory" : ": no such directory"));
  if (!has_file(dir / "config.ini") && !has_file(dir / "summary.json"))
    throw ConfigError(name + " holds neither config.ini nor summary.json: not the output of a varp run");
}

std::string diff_usage(const po::options_description& opts) {
  std::ostringstream os;
  os << "usage: varp diff A B\n\n"
        "What differs between two varp outputs (the --out directories of two runs): their "
        "configurations\n(config.ini, compared parameter by parameter: 4, 4.0 and 4e0 are one value) "
        "and their summaries\n(summary.json, nested keys joined by '.', numbers compared by value and "
        "shown as written), after the\ncommand that wrote them if it differs. Prints a table `key  A  B` "
        "of the differing entries only,\ngrouped, or \"no differences\". Exit status: 0 no differences, "
        "1 differences, 2 trouble (a missing\ndirectory, a run without config.ini and summary.json, a "
        "file that cannot be read).\n\n"
     << opts;
  return os.str();
}

int diff_runs(const std::vector<std::string>& args) {
  po::options_description opts("Options", 100, 50);
  opts.add_options()("help,h", "print this help and exit")("quiet,q", "print nothing; only the exit status");
  po::options_description all;
  all.add(opts).add_options()("run", po::value<std::vector<std::string>>());
  po::positional_options_description positional;
  positional.add("run", -1);
  po::variables_map vm;
  const int style = po::command_line_style::default_style & ~po::command_line_style::allow_guessing;
  po::store(po::command_line_parser(args).options(all).positional(positional).style(style).run(), vm);
  if (vm.count("help")) {
    std::cout << diff_usage(opts);
    return kSame;
  }
  const auto runs = vm.count("run") ? vm["run"].as<std::vector<std::string>>() : std::vector<std::string>{};
  if (runs.size() != 2)
    throw UsageError("expected two directories (varp diff A B), got " + std::to_string(runs.size()));
  const fs::path a = runs[0], b = runs[1];
  check_run(a, "A");
  check_run(b, "B");
  const std::vector<DiffGroup> groups{run_group(a, b), config_group(a, b), summary_group(a, b)};
  const bool differs =
      std::any_of(groups.begin(), groups.end(), [](const DiffGroup& g) { return g.differs(); });
  if (vm.count("quiet")) return differs ? kDifferent : kSame;
  if (differs)
    print_table(std::cout, a, b, groups);
  else
    std::cout << "no differences between " << text::quoted(a.string()) << " and " << text::quoted(b.string())
              << "\n";
  return differs ? kDifferent : kSame;
}

}  // namespace

int diff_command(const Args& args) {
  // Exit 1 means "different" here, so every failure is reported as trouble (2), as diff does.
  return guarded("diff", [&]() -> int {
    try {
      return diff_runs(args);
    } catch (const ConfigError&) {
      throw;
    } catch (const UsageError&) {
      throw;
    } catch (const po::error&) {
      throw;
    } catch (const std::exception& e) {
      throw ConfigError(e.what());
    }
  });
}

}  // namespace varp::cli
