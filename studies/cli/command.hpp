// Shared command-line plumbing of the `varp` subcommands: the options every run-type subcommand
// has (--out, --config, --scenario, --quiet, --help and one --section.key per registry parameter),
// building the effective Config from them, and the error/exit-code convention:
//   0 ok; 1 runtime failure; 2 usage or configuration error; 3 flight stopped (non-ok status).
// Every error goes to stderr as "varp <sub>: <message>".
//
// A study subcommand is written as
//   int run_converge(const std::vector<std::string>& args) {
//     return cli::guarded("converge", [&] {
//       cli::RunCommand cmd("converge", "--out DIR [options]", "What it does.");
//       cmd.own_options().add_options()("levels", po::value<int>()->default_value(6), "...");
//       if (!cmd.parse(args)) return cli::exit_ok;  // --help
//       validate(cmd.config());
//       OutputDir dir(cmd.require_out());
//       ...
//     });
//   }
#pragma once

#include <boost/program_options.hpp>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "varp/sim/catalog.hpp"
#include "varp/sim/config.hpp"
#include "varp/studies/engine/run_record.hpp"

namespace varp::cli {

namespace po = boost::program_options;

enum ExitCode : int { exit_ok = 0, exit_failure = 1, exit_usage = 2, exit_flight_stopped = 3 };

/// A usage error (exit 2): a missing required option, a stray argument, ...
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The process's command line (set once by main), for manifests.
void set_invocation(int argc, const char* const* argv);
const std::vector<std::string>& invocation();

/// Whether a command starts from one base scenario (--scenario NAME) or flies a set of scenarios
/// named by its own options (compare, optimize, reproduce: --scenarios), and so offers no --scenario.
enum class ScenarioOption { offered, not_offered };

/// --config FILE (repeatable) and, when offered, --scenario NAME.
po::options_description config_options(ScenarioOption scenario = ScenarioOption::offered);

/// One --section.key option per registry parameter (string values, parsed by set_param), one
/// group per section; the descriptions show the defaults of a default Config.
std::vector<po::options_description> parameter_options();

/// The effective configuration, in layers: the registry's defaults, then the scenario (--scenario,
/// else the catalog's kDefaultScenario), then each --config file in the order given (later files win), then the
/// parameter flags. Not validated. Throws ConfigError. A command that offers no --scenario (it
/// applies each of its scenarios per flight) gets no scenario layer: defaults, files, flags.
Config build_config(const po::variables_map& vm, ScenarioOption scenario = ScenarioOption::offered);

/// Apply the config files (--config, in order), then the parameter flags, on top of cfg (for
/// studies that start from their own base configurations, e.g. each catalog scenario). Throws
/// ConfigError.
void apply_overrides(Config& cfg, const po::variables_map& vm);

/// The catalog scenario `name`, then the config files and the parameter flags of vm on top (the
/// configuration of one flight of a study over scenarios). An unknown scenario is reported under
/// `option`: ConfigError("--scenarios: unknown scenario 'x' (valid: ...)").
Config scenario_with_overrides(const std::string& name, const po::variables_map& vm, const std::string& option);

/// Parser of a run-type subcommand: --help, --out, --quiet, config_options(),
/// parameter_options() and the subcommand's own options.
class RunCommand {
 public:
  /// name: "simulate"; synopsis: what follows "varp <name> " in the usage line; about: a short
  /// paragraph for --help.
  RunCommand(std::string name, std::string synopsis, std::string about,
             ScenarioOption scenario = ScenarioOption::offered);

  /// The subcommand's own options: add them before parse().
  po::options_description& own_options() { return own_; }

  /// Parse the arguments after the subcommand name and build the configuration. Returns false if
  /// --help was given (the usage has been printed on stdout). Throws po::error (syntax, unknown
  /// option), UsageError (stray argument) or ConfigError (bad value, config file). Typed options
  /// (--jobs, --seed, a subcommand's counts and tolerances) are read with the registry's strict
  /// number rules: `--seed: expected a non-negative integer, got '-1'`.
  bool parse(const std::vector<std::string>& args);

  const po::variables_map& vm() const { return vm_; }
  const Config& config() const { return config_; }
  Config& config() { return config_; }

  std::optional<std::filesystem::path> out() const;
  /// --out, or UsageError("--out DIR is required").
  std::filesystem::path require_out() const;
  /// The --config files, in the order given (and applied).
  std::vector<std::filesystem::path> config_files() const;
  bool quiet() const;
  /// --check: every option and the configuration were read and checked (as for a run, up to the
  /// first flight); nothing is to be flown or written.
  bool check_only() const;
  /// What a --check run ends with: says on stdout that the options are valid and that nothing was
  /// run; returns exit_ok.
  int report_check() const;
  /// The record of this run for its manifest: the command, the process's command line, the --config files.
  engine::RunRecord run_record() const;

  /// The --help text.
  std::string usage() const;
  const std::string& name() const { return name_; }

 private:
  std::string name_, synopsis_, about_;
  ScenarioOption scenario_;
  po::options_description common_, own_;
  std::vector<po::options_description> params_;
  po::variables_map vm_;
  Config config_;
};

/// "varp <name>: <message>" on stderr.
void print_error(const std::string& name, const std::string& message);

/// Run body() and map exceptions to the exit-code convention, printing them with print_error:
/// ConfigError, UsageError and po::error give 2 (usage errors with a pointer to --help), any other
/// std::exception gives 1.
int guarded(const std::string& name, const std::function<int()>& body);

}  // namespace varp::cli
