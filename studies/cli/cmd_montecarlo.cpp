// `varp montecarlo`: flags -> MonteCarloOptions, run_montecarlo, write_montecarlo, one line.
#include <cstdio>
#include <iostream>

#include "command.hpp"
#include "commands.hpp"
#include "study_options.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/studies/montecarlo/montecarlo.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/text.hpp"

namespace varp::cli {

namespace {

constexpr const char* kMontecarloAbout =
    "Fly N flights of the base configuration (defaults, --scenario, --config, parameter flags)\n"
    "with random initial conditions (init.random = true; flight i has sim.seed =\n"
    "derive_seed(S, i)) and optional random impulses (--disturbance.random_count=K, ...).\n"
    "Success = status ok, settled (time_to_target set) and realizable. Writes DIR/samples.csv\n"
    "(one row per flight), DIR/summary.json (success rate with its 95% Wilson interval,\n"
    "distributions), DIR/failures.csv (with replay commands), DIR/config.ini, DIR/manifest.json.\n"
    "Parallel on --jobs threads and MPI ranks (mpirun -np K varp montecarlo ...), with the same\n"
    "results for any count; an interrupted run resumes from DIR.partial when rerun.";

void print_summary(const studies::MonteCarloResult& r, const std::filesystem::path& out) {
  std::cout << "montecarlo: " << text::count(r.samples.size(), "flight") << ", "
            << text::count(r.successes, "success", "successes") << ": success rate "
            << text_number(r.rate, 4) << " (95% Wilson interval [" << text_number(r.interval.first, 4) << ", " << text_number(r.interval.second, 4)
            << "]); " << r.evaluated << " flown, " << r.resumed << " resumed; wrote " << out.string() << "\n";
}

}  // namespace

int montecarlo_command(const Args& args) {
  return guarded("montecarlo", [&]() -> int {
    RunCommand cmd("montecarlo", "--out DIR [--samples N] [--seed S] [--jobs N] [options]", kMontecarloAbout);
    add_common_options(cmd.own_options(), 1000);
    if (!cmd.parse(args)) return exit_ok;
    const CommonStudyOptions common = read_common_options(cmd.vm());
    studies::MonteCarloOptions o;
    o.samples = read_samples(cmd.vm());
    o.seed = common.seed;
    const std::filesystem::path out = cmd.require_out();
    validate(cmd.config());
    studies::check_montecarlo(o, cmd.config());
    OutputDir::check(out);  // refuse a bad --out before any flight
    if (cmd.check_only()) return cmd.report_check();

    engine::Context ctx(common.jobs, !cmd.quiet());
    ctx.resume_in(out);
    const studies::MonteCarloResult r = studies::run_montecarlo(o, cmd.config(), ctx);
    if (ctx.is_root()) {
      const std::filesystem::path wrote = studies::write_montecarlo(r, cmd.run_record(), out);
      if (!cmd.quiet()) print_summary(r, wrote);
    }
    ctx.finish();
    return exit_ok;
  });
}

}  // namespace varp::cli
