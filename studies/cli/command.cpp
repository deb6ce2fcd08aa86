#include "varp/studies/cli/command.hpp"

#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "varp/sim/catalog.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/suggest.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/engine/read_output.hpp"

namespace varp::cli {

namespace {

constexpr unsigned kLineLength = 100;
constexpr unsigned kMinDescription = 50;

std::vector<std::string>& invocation_storage() {
  static std::vector<std::string> argv;
  return argv;
}

/// Long options only by their exact names (no guessing of abbreviations: `--sim.d` is an error,
/// not --sim.dt), `--name=value` or `--name value`.
constexpr int kStyle = po::command_line_style::default_style & ~po::command_line_style::allow_guessing;

template <class T>
bool holds(const po::value_semantic* s) {
  return dynamic_cast<const po::typed_value<T>*>(s) != nullptr;
}

/// Reads the numeric values of typed options (--jobs, --seed, --samples, a subcommand's counts and
/// tolerances) as the registry reads numbers, and leaves their canonical text for boost to convert.
/// Boost alone would turn "-1" into 2^64 - 1 for an unsigned option, take "nan" and "inf" for a
/// double, and word its refusals as "the argument ('abc') for option '--seed' is invalid".
void read_typed_values(po::parsed_options& parsed, const po::options_description& all) {
  for (auto& o : parsed.options) {
    const po::option_description* d = o.string_key.empty() ? nullptr : all.find_nothrow(o.string_key, false);
    if (!d || o.value.size() != 1) continue;
    const po::value_semantic* s = d->semantic().get();
    std::string& v = o.value.front();
    if (holds<int>(s))
      v = std::to_string(parse_integer_text(o.string_key, v, std::numeric_limits<int>::min(),
                                            std::numeric_limits<int>::max()));
    else if (holds<long>(s) || holds<long long>(s))
      v = std::to_string(parse_integer_text(o.string_key, v, std::numeric_limits<long long>::min(),
                                            std::numeric_limits<long long>::max()));
    else if (holds<unsigned long>(s) || holds<unsigned long long>(s))
      v = std::to_string(parse_unsigned_text(o.string_key, v));
    else if (holds<double>(s))
      v = format_number(parse_number_text(o.string_key, v));
  }
}

}  // namespace

void set_invocation(int argc, const char* const* argv) {
  auto& v = invocation_storage();
  v.assign(argv, argv + argc);
}

const std::vector<std::string>& invocation() { return invocation_storage(); }

po::options_description config_options(ScenarioOption scenario) {
  const bool offered = scenario == ScenarioOption::offered;
  po::options_description d(offered ? "Configuration, in layers: defaults, then --scenario, then each --config in "
                                      "order, then parameter flags"
                                    : "Configuration, in layers: each scenario's, then each --config in order, "
                                      "then parameter flags",
                            kLineLength, kMinDescription);
  if (offered)
    d.add_options()("scenario", po::value<std::string>()->value_name("NAME"),
                    (std::string("start from a catalog scenario (see 'varp scenarios'; default: ") +
                     kDefaultScenario + ")").c_str());
  d.add_options()
      ("config", po::value<std::vector<std::string>>()->composing()->value_name("FILE"),
       "INI file of parameters ([section] key = value), e.g. a run's config.ini; may be repeated, later "
       "files win (a vehicle file, then an optimiser's best_config.ini, ...)");
  return d;
}

std::vector<po::options_description> parameter_options() {
  std::vector<po::options_description> groups;
  const Config defaults;
  std::string section;
  for (const auto& p : param_table()) {
    if (p.section() != section) {
      section = p.section();
      groups.emplace_back("[" + section + "] parameters", kLineLength, kMinDescription);
    }
    std::string def = p.get(defaults);
    std::string doc = p.doc + " (default: " + (def.empty() ? std::string("none") : def) + ")";
    groups.back().add_options()(p.name.c_str(), po::value<std::string>()->value_name(value_hint(p.type)),
                                doc.c_str());
  }
  return groups;
}

Config scenario_with_overrides(const std::string& name, const po::variables_map& vm, const std::string& option) {
  Config c;
  try {
    apply_scenario(c, name);
  } catch (const ConfigError& e) {
    std::string what = e.what();
    const std::string prefix = "--scenario: ";
    if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
    throw ConfigError(option + ": " + what);
  }
  apply_overrides(c, vm);
  return c;
}

void apply_overrides(Config& cfg, const po::variables_map& vm) {
  if (vm.count("config"))
    for (const std::string& file : vm["config"].as<std::vector<std::string>>()) {
      if (file.empty()) throw ConfigError("--config: expected a file name, got ''");
      load_ini(cfg, file);
    }
  for (const auto& p : param_table())
    if (vm.count(p.name)) p.set(cfg, vm[p.name].as<std::string>());
}

Config build_config(const po::variables_map& vm, ScenarioOption scenario) {
  Config cfg;
  if (scenario == ScenarioOption::offered)
    apply_scenario(cfg, vm.count("scenario") ? vm["scenario"].as<std::string>() : std::string(kDefaultScenario));
  apply_overrides(cfg, vm);
  return cfg;
}

RunCommand::RunCommand(std::string name, std::string synopsis, std::string about, ScenarioOption scenario)
    : name_(std::move(name)),
      synopsis_(std::move(synopsis)),
      about_(std::move(about)),
      scenario_(scenario),
      common_("Options", kLineLength, kMinDescription),
      own_("Options of 'varp " + name_ + "'", kLineLength, kMinDescription),
      params_(parameter_options()) {
  common_.add_options()
      ("help,h", "print this help and exit")
      ("out", po::value<std::string>()->value_name("DIR"),
       "results directory (written under a temporary name, renamed when complete; an older "
       "output of this command of that name is replaced, another command's only with --force)")
      ("quiet,q", "print nothing on stdout")
      ("check", "read and check every option and the configuration, then stop: nothing is flown or written")
      ("force", "replace an --out directory that another varp command wrote (without it, that is "
                "refused: it would lose that command's results)");
}

namespace {
/// Boost's unknown_option with the nearest valid option appended to its message ("did you mean"):
/// still a po::unknown_option for whoever catches it.
class UnknownOptionWithHint : public po::unknown_option {
 public:
  UnknownOptionWithHint(const po::unknown_option& e, const std::string& hint)
      : po::unknown_option(e), message_(std::string(e.what()) + hint) {}
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  std::string message_;
};
}  // namespace

bool RunCommand::parse(const std::vector<std::string>& args) {
  po::options_description all;
  all.add(common_).add(own_).add(config_options(scenario_));
  for (const auto& g : params_) all.add(g);
  // Boost reads "---name=" as "--name" with an empty value and reports it under --name, "--=" as
  // an empty value of no option and "--=x" as the argument "x": refuse them as the unrecognised
  // options they are (anywhere: a "--" may be the value of an option rather than the end of them).
  for (const auto& a : args)
    if (a.rfind("---", 0) == 0 || a.rfind("--=", 0) == 0) throw po::unknown_option(a);
  // "--name=" is the empty value of --name (how the help's "empty = ..." parameters are reset).
  // Boost refuses an empty adjacent value: it parses a placeholder, replaced by "" afterwards.
  const std::string kEmpty = "\x1f(empty)";
  std::vector<std::string> words;
  for (const auto& a : args) {
    const po::option_description* d =
        a.size() > 3 && a.rfind("--", 0) == 0 && a.back() == '=' ? all.find_nothrow(a.substr(2, a.size() - 3), false)
                                                                 : nullptr;
    words.push_back(d && d->semantic()->max_tokens() > 0 ? a + kEmpty : a);
  }
  po::parsed_options parsed = [&] {
    try {
      return po::command_line_parser(words).options(all).style(kStyle).run();
    } catch (const po::unknown_option& e) {
      std::vector<std::string> names;
      for (const auto& o : all.options()) names.push_back("--" + o->long_name());
      const std::string opt = e.get_option_name();
      throw UnknownOptionWithHint(e, text::did_you_mean(opt.substr(0, opt.find('=')), names));
    }
  }();
  for (auto& o : parsed.options)
    for (auto& v : o.value)
      if (v == kEmpty) v.clear();
  for (const auto& o : parsed.options)
    if (o.position_key != -1 && !o.value.empty())
      throw UsageError("unexpected argument " + text::quoted(o.value.front()) +
                       " (options take the form --name=value or --name value)");
  read_typed_values(parsed, all);
  po::store(parsed, vm_);
  po::notify(vm_);
  if (vm_.count("help")) {
    std::cout << usage();
    return false;
  }
  config_ = build_config(vm_, scenario_);
  return true;
}

std::optional<std::filesystem::path> RunCommand::out() const {
  if (!vm_.count("out")) return std::nullopt;
  return std::filesystem::path(vm_["out"].as<std::string>());
}


std::filesystem::path RunCommand::require_out() const {
  auto o = out();
  if (!o || o->empty()) throw UsageError("--out DIR is required");
  // Replacing another command's results loses them: only with --force. (`varp reproduce` updates a
  // results tree entry by entry, and its entries are its own studies.)
  if (name_ != "reproduce" && !vm_.count("force")) {
    std::string owner;
    try {
      owner = engine::read_manifest_owner(*o);
    } catch (const std::runtime_error& e) {
      throw ConfigError("--out: " + text::quoted(o->string()) + " holds a manifest varp cannot read (" + e.what() +
                        "); choose another --out, or pass --force to replace it");
    }
    if (!owner.empty() && owner != name_)
      throw ConfigError("--out: " + text::quoted(o->string()) + " holds the output of 'varp " + owner +
                        "'; replacing it would lose those results: choose another --out, or pass "
                        "--force to replace it");
  }
  return *o;
}

std::vector<std::filesystem::path> RunCommand::config_files() const {
  std::vector<std::filesystem::path> files;
  if (vm_.count("config"))
    for (const auto& f : vm_["config"].as<std::vector<std::string>>()) files.emplace_back(f);
  return files;
}

bool RunCommand::quiet() const { return vm_.count("quiet") > 0; }

bool RunCommand::check_only() const { return vm_.count("check") > 0; }

int RunCommand::report_check() const {
  if (!quiet()) std::cout << "varp " << name_ << ": options and configuration valid; nothing run (--check)\n";
  return exit_ok;
}

engine::RunRecord RunCommand::run_record() const {
  std::vector<std::string> files;
  for (const auto& f : config_files()) files.push_back(f.string());
  return {name_, invocation(), files};
}

std::string RunCommand::usage() const {
  // One description holding every group, so that the columns line up across groups.
  po::options_description all("", kLineLength, kMinDescription);
  all.add(common_);
  if (!own_.options().empty()) all.add(own_);
  all.add(config_options(scenario_));
  po::options_description params(
      "Parameters (--section.key=VALUE or --section.key VALUE; vectors x,y,z; lists separated by ';'\n"
      "(targets, impulses) or ',' (times); the same keys in a --config file under [section])",
      kLineLength, kMinDescription);
  for (const auto& g : params_) params.add(g);
  all.add(params);
  std::ostringstream os;
  os << "usage: varp " << name_ << ' ' << synopsis_ << "\n\n" << about_ << "\n" << all;
  return os.str();
}

void print_error(const std::string& name, const std::string& message) {
  std::cerr << "varp " << name << ": " << message << std::endl;
}

int guarded(const std::string& name, const std::function<int()>& body) {
  const std::string hint = " (see 'varp " + name + " --help')";
  try {
    return body();
  } catch (const ConfigError& e) {
    print_error(name, e.what());
    return exit_usage;
  } catch (const UsageError& e) {
    print_error(name, e.what() + hint);
    return exit_usage;
  } catch (const po::error& e) {
    print_error(name, e.what() + hint);
    return exit_usage;
  } catch (const std::exception& e) {
    print_error(name, e.what());
    return exit_failure;
  }
}

}  // namespace varp::cli
