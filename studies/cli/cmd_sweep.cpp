// `varp sweep`: flags -> SweepOptions, plan_sweep, run_sweep, write_sweep, one line.
#include <iostream>

#include "command.hpp"
#include "commands.hpp"
#include "study_options.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/studies/sweep/sweep.hpp"

namespace varp::cli {

namespace {

constexpr const char* kSweepAbout =
    "Parameter study over numeric section.key parameters (a unique bare key works too: C1):\n"
    "  list      --points \"C1=2,C2=0.01; C1=4,C2=0.02\" | --points-file F (CSV, header of names)\n"
    "  vector    --from \"a=v,...\" --to \"a=v,...\" --steps N           (N+1 points)\n"
    "  centered  --center \"a=v,...\" --step-sizes \"a=d,...\" --steps-per-axis K (2K per axis + 1)\n"
    "  grid      --bounds \"a=lo:hi,...\" --partitions \"a=n,...\"|n     ((n+1) per axis, tensor)\n"
    "  lhs       --bounds \"a=lo:hi,...\" --samples N --seed S          (Latin hypercube)\n"
    "One flight per point from the base configuration (its sim.seed kept). Writes DIR/sweep.csv\n"
    "(index, parameters, status, responses), DIR/summary.json, DIR/config.ini, DIR/manifest.json.\n"
    "Parallel on --jobs threads and MPI ranks; an interrupted run resumes when rerun.";

void add_sweep_options(po::options_description& opts) {
  opts.add_options()
      ("method", po::value<std::string>()->value_name("M"), "list | vector | centered | grid | lhs")
      ("points", po::value<std::string>()->value_name("P;P;..."), "list: points 'a=v,b=w; a=v,b=w'")
      ("points-file", po::value<std::string>()->value_name("FILE"), "list: CSV of points, header of names")
      ("from", po::value<std::string>()->value_name("a=v,..."), "vector: first point")
      ("to", po::value<std::string>()->value_name("a=v,..."), "vector: last point")
      ("steps", po::value<std::string>()->value_name("N"), "vector: N steps (N+1 points)")
      ("center", po::value<std::string>()->value_name("a=v,..."), "centered: the center")
      ("step-sizes", po::value<std::string>()->value_name("a=d,..."), "centered: step per parameter")
      ("steps-per-axis", po::value<std::string>()->value_name("K"), "centered: K steps each way")
      ("bounds", po::value<std::string>()->value_name("a=lo:hi,..."), "grid, lhs: bounds")
      ("partitions", po::value<std::string>()->value_name("a=n,...|n"), "grid: intervals per axis")
      ("responses", po::value<std::string>()->value_name("R,..."),
       ("metrics to record (default: all): " + text::join(metric_names())).c_str());
  add_common_options(opts, 10, "lhs: number of samples");
}

std::optional<std::string> text(const po::variables_map& vm, const std::string& name) {
  if (!vm.count(name) || vm[name].defaulted()) return std::nullopt;
  return vm[name].as<std::string>();
}

/// --method: required (a usage error), one of the methods (a configuration error).
std::string read_method(const po::variables_map& vm) {
  if (!vm.count("method"))
    throw UsageError("--method is required (" + text::join(studies::sweep_methods()) + ")");
  const std::string method(text::trim(vm["method"].as<std::string>()));
  studies::check_sweep_method(method);
  return method;
}

/// The method options as given (checked by the study).
void read_method_options(const po::variables_map& vm, studies::SweepOptions& o) {
  o.points = text(vm, "points");
  o.points_file = text(vm, "points-file");
  o.from = text(vm, "from");
  o.to = text(vm, "to");
  o.steps = text(vm, "steps");
  o.center = text(vm, "center");
  o.step_sizes = text(vm, "step-sizes");
  o.steps_per_axis = text(vm, "steps-per-axis");
  o.bounds = text(vm, "bounds");
  o.partitions = text(vm, "partitions");
  if (vm.count("samples")) o.samples = vm["samples"].as<std::size_t>();
  o.samples_given = vm.count("samples") && !vm["samples"].defaulted();
}

void print_summary(const studies::SweepResult& r, const std::filesystem::path& written) {
  std::string names;
  for (const auto* p : r.plan.design.params) names += (names.empty() ? "" : ", ") + p->name;
  std::cout << "sweep: " << text::count(r.points.size(), "evaluation") << " (" << r.plan.options.method << " over " << names
            << "), " << r.by_status.at("ok") << " ok; " << r.evaluated << " flown, " << r.resumed
            << " resumed; wrote " << written.string() << "\n";
}

}  // namespace

int sweep_command(const Args& args) {
  return guarded("sweep", [&]() -> int {
    RunCommand cmd("sweep", "--method M --out DIR [method options] [--responses R,...] [options]", kSweepAbout);
    add_sweep_options(cmd.own_options());
    if (!cmd.parse(args)) return exit_ok;
    const po::variables_map& vm = cmd.vm();
    const CommonStudyOptions common = read_common_options(vm);
    studies::SweepOptions o;
    o.method = read_method(vm);
    o.seed = common.seed;
    const std::filesystem::path out = cmd.require_out();
    validate(cmd.config());
    if (vm.count("responses")) o.responses = text::split_fields(vm["responses"].as<std::string>(), ',');
    studies::check_sweep_responses(o.responses);
    read_method_options(vm, o);
    if (const std::string why = studies::sweep_usage_problem(o); !why.empty()) throw UsageError(why);
    const studies::SweepPlan plan = studies::plan_sweep(o, cmd.config());
    OutputDir::check(out);  // refuse a bad --out before any flight
    if (cmd.check_only()) return cmd.report_check();

    engine::Context ctx(common.jobs, !cmd.quiet());
    ctx.resume_in(out);
    const studies::SweepResult r = studies::run_sweep(plan, ctx);
    if (ctx.is_root()) {
      const std::filesystem::path written = studies::write_sweep(r, cmd.run_record(), out);
      if (!cmd.quiet()) print_summary(r, written);
    }
    ctx.finish();
    return exit_ok;
  });
}

}  // namespace varp::cli
