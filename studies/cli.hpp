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

#include "config.hpp"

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

/// argv as one line a POSIX shell would split back into argv (arguments quoted where needed).
std::string shell_join(const std::vector<std::string>& argv);

/// --config FILE and --scenario NAME.
po::options_description config_options();

/// One --section.key option per registry parameter (string values, parsed by set_param), one
/// group per section; the descriptions show the defaults of a default Config.
std::vector<po::options_description> parameter_options();

/// The effective configuration: defaults, then the scenario (--scenario), then the config file
/// (--config), then the parameter flags. Not validated. Throws ConfigError.
Config build_config(const po::variables_map& vm);

/// Apply the config file (--config), then the parameter flags, on top of cfg (for studies that
/// start from their own base configurations, e.g. each catalog scenario). Throws ConfigError.
void apply_overrides(Config& cfg, const po::variables_map& vm);

/// The catalog scenario `name`, then the config file and the parameter flags of vm on top (the
/// configuration of one flight of a study over scenarios). An unknown scenario is reported under
/// `option`: ConfigError("--scenarios: unknown scenario 'x' (valid: ...)").
Config scenario_with_overrides(const std::string& name, const po::variables_map& vm, const std::string& option);

/// Parser of a run-type subcommand: --help, --out, --quiet, config_options(),
/// parameter_options() and the subcommand's own options.
class RunCommand {
 public:
  /// name: "simulate"; synopsis: what follows "varp <name> " in the usage line; about: a short
  /// paragraph for --help.
  RunCommand(std::string name, std::string synopsis, std::string about);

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
  /// --config, if given.
  std::optional<std::filesystem::path> config_file() const;
  bool quiet() const;

  /// The --help text.
  std::string usage() const;
  const std::string& name() const { return name_; }

 private:
  std::string name_, synopsis_, about_;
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
