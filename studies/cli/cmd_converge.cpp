// `varp converge`: flags -> ConvergeOptions, run_converge, write_converge, one line.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "commands.hpp"
#include "study_options.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/converge/converge.hpp"
#include "varp/studies/engine/output_dir.hpp"

namespace varp::cli {

namespace {

constexpr const char* kConvergeAbout =
    "Convergence study: for each scheme, the error at sim.tf against a reference over a step "
    "sequence\n(fixed-step schemes) or a tolerance sequence (adaptive and SUNDIALS schemes); "
    "orders (least-squares\nslope over the asymptotic range), invariants, work-precision and "
    "the cost to reach errors 1e-4,\n1e-6, 1e-8, 1e-10; prints the fitted orders. Writes convergence.csv, orders.json, "
    "work_precision.csv, cost_to_reach.csv,\nreference.json, config.ini, manifest.json.";

/// "0.01,0.005": positive finite numbers separated by commas.
std::vector<double> parse_doubles(const std::string& opt, const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t pos = 0;
    double x = 0.0;
    try {
      x = std::stod(item, &pos);
    } catch (...) {
      pos = 0;
    }
    while (pos < item.size() && std::isspace(static_cast<unsigned char>(item[pos]))) ++pos;
    if (item.empty() || pos != item.size() || !(x > 0.0) || !std::isfinite(x))
      throw ConfigError(opt + ": expected positive numbers separated by commas, got '" + text + "'");
    v.push_back(x);
  }
  if (v.empty()) throw ConfigError(opt + ": empty list");
  return v;
}

/// "a, b": the names, trimmed, empty items skipped.
std::vector<std::string> parse_names(const std::string& text) {
  std::vector<std::string> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    if (b != std::string::npos) v.push_back(item.substr(b, e - b + 1));
  }
  return v;
}

studies::ConvergeOptions read_converge_options(const po::variables_map& vm, const CommonStudyOptions& common) {
  studies::ConvergeOptions o;
  o.problem = vm["problem"].as<std::string>();
  if (vm.count("schemes")) o.schemes = parse_names(vm["schemes"].as<std::string>());
  o.dts = parse_doubles("--dts", vm["dts"].as<std::string>());
  o.tols = parse_doubles("--tols", vm["tols"].as<std::string>());
  o.repeats = vm["repeats"].as<int>();
  o.seed = common.seed;
  return o;
}

/// The fitted orders, one line per scheme: nominal order, fitted slope (against h for the fixed-step
/// schemes, against the tolerance for the others) and the range it was fitted over.
std::string orders_table(const studies::ConvergeResult& r) {
  std::ostringstream os;
  os << "  scheme              nominal  fitted  over\n";
  for (const auto& o : r.orders) {
    std::string name = o.scheme;
    name.resize(std::max<std::size_t>(name.size(), 20), ' ');
    std::string nominal = std::to_string(o.nominal_order);
    nominal.resize(9, ' ');
    os << "  " << name << nominal;
    if (o.estimate.fit) {
      std::string fitted = format_number(std::round(o.estimate.fit->slope * 1000.0) / 1000.0);
      fitted.resize(std::max<std::size_t>(fitted.size() + 1, 8), ' ');
      os << fitted << (o.adaptive ? "tol " : "dt ") << format_number(o.estimate.h_min) << " .. "
         << format_number(o.estimate.h_max) << (o.adaptive ? "" : " s");
      if (o.deficient().value_or(false)) os << "  DEFICIENT: below its nominal order";
    } else {
      os << "n/a     " << o.estimate.note;
    }
    os << "\n";
  }
  return os.str();
}

}  // namespace

int converge_command(const Args& args) {
  return guarded("converge", [&]() -> int {
    RunCommand cmd("converge", "--out DIR [options]", kConvergeAbout);
    cmd.own_options().add_options()
        ("problem", po::value<std::string>()->default_value("flight"),
         "flight | rigid-body | so3-varp (see the file header)")
        ("schemes", po::value<std::string>(),
         "comma-separated schemes (default: all but the negative control rkmk4-bad-weights)")
        ("dts", po::value<std::string>()->default_value("0.04,0.02,0.01,0.005,0.0025,0.00125"),
         "steps of the fixed-step schemes (s)")
        ("tols", po::value<std::string>()->default_value("1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10"),
         "tolerances (rtol = atol) of the adaptive schemes")
        ("repeats", po::value<int>()->default_value(3), "timed repetitions per run (median)");
    add_common_options(cmd.own_options());
    if (!cmd.parse(args)) return exit_ok;
    const CommonStudyOptions common = read_common_options(cmd.vm());
    validate(cmd.config());
    const std::filesystem::path out = cmd.require_out();
    const studies::ConvergeOptions o = read_converge_options(cmd.vm(), common);
    studies::check_converge(o, cmd.config());
    OutputDir::check(out);  // refuse a bad --out before any integration
    if (cmd.check_only()) return cmd.report_check();

    engine::Context ctx(common.jobs, !cmd.quiet());
    ctx.resume_in(out);
    const studies::ConvergeResult r = studies::run_converge(o, cmd.config(), ctx);
    if (ctx.is_root()) {
      studies::write_converge(r, cmd.run_record(), out);
      // The directory as OutputDir names it (a trailing separator dropped).
      const std::filesystem::path shown = out.has_filename() ? out : out.parent_path();
      if (!cmd.quiet())
        std::cout << "converge (" << o.problem << "): reference difference " << format_number(r.reference.difference)
                  << "; wrote " << shown.string() << "\n"
                  << orders_table(r);
    }
    ctx.finish();
    return exit_ok;
  });
}

}  // namespace varp::cli
