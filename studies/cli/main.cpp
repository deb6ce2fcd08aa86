// The `varp` command: `varp <command> [options]`, one function per subcommand.
#include <csignal>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "command.hpp"
#include "commands.hpp"
#include "varp/studies/engine/parallel.hpp"
#include "varp/version.hpp"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

const std::vector<Command>& commands() {
  static const std::vector<Command> list{
      {"simulate", "fly one flight; write its trajectory, summary, config and manifest", varp::cli::simulate_command},
      {"scenarios", "list the scenario catalog (the paper's experiments)", varp::cli::scenarios_command},
      {"reproduce", "reproduce the paper's figures from the catalog", varp::cli::reproduce_command},
      {"converge", "convergence study: error against dt or tolerance, orders, work-precision", varp::cli::converge_command},
      {"stability", "largest stable step, linearised hover, gain maps, basins of attraction", varp::cli::stability_command},
      {"montecarlo", "random-initial-condition flights: success rate and distributions", varp::cli::montecarlo_command},
      {"sweep", "parameter studies (list, vector, centered, grid, lhs) over any parameters", varp::cli::sweep_command},
      {"compare", "control laws side by side over the catalog (and random flights) on a plant", varp::cli::compare_command},
      {"optimize", "NLopt search of the gains: time to target and effort under rotor limits", varp::cli::optimize_command},
      {"plot", "draw the figures of a varp output directory (its command's figure script)", varp::cli::plot_command},
      {"diff", "what differs between two runs: their configurations and summaries side by side", varp::cli::diff_command},
  };
  return list;
}

std::string command_names() {
  std::string s;
  for (const auto& c : commands()) s += (s.empty() ? "" : ", ") + std::string(c.name);
  return s;
}

void usage(std::ostream& os) {
  os << "usage: varp <command> [options]\n\n"
        "Simulation and study toolkit for the double-VARP quadcopter controller.\n\n"
        "commands:\n";
  for (const auto& c : commands()) {
    const std::string name = c.name;
    os << "  " << name << std::string(name.size() < 12 ? 12 - name.size() : 1, ' ') << c.summary << '\n';
  }
  os << "\n'varp <command> --help' lists a command's options.\n"
        "'varp --version' prints the version.\n";
}

}  // namespace

int main(int argc, char** argv) {
  // A write past the file-size limit (ulimit -f) would kill the process with SIGXFSZ, leaving its
  // temporary directories behind without a word; ignored, the write fails with EFBIG like any
  // other write error (a full disk), which the writers report and clean up after.
  std::signal(SIGXFSZ, SIG_IGN);
  varp::engine::mpi_init(&argc, &argv);
  varp::cli::set_invocation(argc, argv);
  if (argc < 2) {
    usage(std::cerr);
    return varp::cli::exit_usage;
  }
  const std::string first = argv[1];
  if (first == "--help" || first == "-h" || first == "help") {
    if (first == "help" && argc > 2) {
      for (const auto& c : commands())
        if (std::strcmp(c.name, argv[2]) == 0) return c.run({"--help"});
      std::cerr << "varp: unknown command '" << argv[2] << "' (commands: " << command_names() << ")\n";
      return varp::cli::exit_usage;
    }
    usage(std::cout);
    return varp::cli::exit_ok;
  }
  if (first == "--version") {
    std::cout << "varp " VARP_VERSION "\n";
    return varp::cli::exit_ok;
  }
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& c : commands())
    if (first == c.name) return varp::cli::guarded(c.name, [&] { return c.run(args); });
  if (!first.empty() && first.front() == '-')
    std::cerr << "varp: unknown option '" << first << "': a command comes first (commands: "
              << command_names() << ")\n";
  else
    std::cerr << "varp: unknown command '" << first << "' (commands: " << command_names() << ")\n";
  return varp::cli::exit_usage;
}
