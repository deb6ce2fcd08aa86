// `varp reproduce`: the paper's experiments (the scenario catalog) into OUT/paper/<scenario>/, with
// OUT/paper/summary.csv and a Markdown table OUT/paper/summary.md; the studies of
// reproduce_studies() (convergence, stability, Monte Carlo, controller comparison) into
// OUT/<study>/, each with its figures (studies/plots/<plot>.py); and the report OUT/README.md
// (studies/plots/report.py). --quick shrinks the studies (the report test). Everything is built
// in a temporary tree beside OUT and moved into OUT when complete (see run_reproduce).

#include <cmath>
#include <iostream>
#include <sstream>
#include <tuple>

#include "varp/sim/catalog.hpp"
#include "varp/studies/cli/command.hpp"
#include "varp/studies/cli/commands.hpp"
#include "varp/studies/cli/figure_scripts.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/summary_json.hpp"
#include "varp/sim/trajectory_csv.hpp"
#include "varp/studies/engine/run_record.hpp"
#include "varp/sim/text.hpp"
#include "varp/version.hpp"
#include "varp/sim/flight.hpp"

namespace varp {

namespace fs = std::filesystem;

namespace {

std::string num(double x, int prec = 4) {
  if (!std::isfinite(x)) return "n/a";
  std::ostringstream os;
  os.precision(prec);
  os << x;
  return os.str();
}
std::string num(const std::optional<double>& x, int prec = 4) { return x ? num(*x, prec) : "never"; }

struct Row {
  Scenario sc;
  Config cfg;
  Summary s;
  // The same flight with eq. (26)'s spin signs as written (vehicle.rotor_spin = paper): on the ideal
  // plant the same trajectory, with the h x W and hdot terms of eq. (69)'s reported torque flipped.
  Summary eq26;
};

/// cfg with vehicle.rotor_spin = paper (eq. 26 as written).
Config with_eq26_spins(Config cfg) {
  cfg.vehicle.rotor_spin = RotorSpin::paper;
  return cfg;
}

std::string summary_csv(const std::vector<Row>& rows) {
  std::string out =
      "scenario,figure,status,time_to_target_s,first_arrival_s,final_distance_m,max_tilt_deg,"
      "peak_effort,integrated_effort,min_rpm,max_rpm,realizable,targets_reached,targets,tf_s,"
      "peak_effort_eq26,integrated_effort_eq26,min_rpm_eq26,max_rpm_eq26\n";
  for (const auto& r : rows) {
    const auto opt = [](const std::optional<double>& x) { return x ? csv_number(*x) : std::string(); };
    out += r.sc.name + "," + r.sc.figure + "," + to_string(r.s.status) + "," + opt(r.s.time_to_target) +
           "," + opt(r.s.first_arrival) + "," + csv_number(r.s.final_distance) + "," +
           csv_number(r.s.max_tilt_deg) + "," + csv_number(r.s.peak_effort) + "," +
           csv_number(r.s.integrated_effort) + "," + csv_number(rad_to_rpm(r.s.min_rotor_speed)) + "," +
           csv_number(rad_to_rpm(r.s.max_rotor_speed)) + "," + (r.s.realizable ? "true" : "false") +
           "," + std::to_string(r.s.targets_reached) + "," +
           std::to_string(r.cfg.target.list.size() + 1) + "," + csv_number(r.cfg.sim.tf) + "," +
           csv_number(r.eq26.peak_effort) + "," + csv_number(r.eq26.integrated_effort) + "," +
           csv_number(rad_to_rpm(r.eq26.min_rotor_speed)) + "," +
           csv_number(rad_to_rpm(r.eq26.max_rotor_speed)) + "\n";
  }
  return out;
}

/// The obstacle scenarios' table (docs/obstacles.md): outcome, clearance and forbidden distance.
std::string obstacle_summary_csv(const std::vector<Row>& rows) {
  std::string out =
      "scenario,status,time_to_target_s,final_distance_m,max_tilt_deg,min_clearance_m,"
      "min_clearance_obstacle,min_clearance_t_s,min_forbidden_distance_rad,min_forbidden_t_s,tf_s\n";
  const auto opt = [](const std::optional<double>& x) { return x ? csv_number(*x) : std::string(); };
  for (const auto& r : rows) {
    const auto& c = r.s.min_clearance;
    const auto& f = r.s.min_forbidden_distance;
    out += r.sc.name + "," + to_string(r.s.status) + "," + opt(r.s.time_to_target) + "," +
           csv_number(r.s.final_distance) + "," + csv_number(r.s.max_tilt_deg) + "," +
           (c ? csv_number(c->m) + "," + std::to_string(c->obstacle) + "," + csv_number(c->t_s) : ",,") + "," +
           (f ? csv_number(f->rad) + "," + csv_number(f->t_s) : ",") + "," + csv_number(r.cfg.sim.tf) + "\n";
  }
  return out;
}

std::string obstacle_summary_md(const std::vector<Row>& rows) {
  std::string out =
      "| scenario | status | time to target (s) | final distance (m) | max tilt (deg) | smallest clearance (m) "
      "| at (s) | smallest forbidden distance (rad) |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    const auto& c = r.s.min_clearance;
    const auto& f = r.s.min_forbidden_distance;
    out += "| [" + r.sc.name + "](" + r.sc.name + "/summary.json) | " + to_string(r.s.status) + " | " +
           num(r.s.time_to_target) + " | " + num(r.s.final_distance, 3) + " | " + num(r.s.max_tilt_deg, 3) +
           " | " + (c ? num(c->m, 3) : "-") + " | " + (c ? num(c->t_s, 4) : "-") + " | " +
           (f ? num(f->rad, 3) : "-") + " |\n";
  }
  return out;
}

std::string summary_md(const std::vector<Row>& rows) {
  std::string out =
      "| scenario | paper | status | time to target (s) | first arrival (s) | final distance (m) | "
      "max tilt (deg) | peak effort (rad/s^2) | rotor speed (rpm) | realizable |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    out += "| [" + r.sc.name + "](" + r.sc.name + "/summary.json) | " + r.sc.figure + " | " +
           to_string(r.s.status) + " | " + num(r.s.time_to_target) + " | " + num(r.s.first_arrival) +
           " | " + num(r.s.final_distance, 3) + " | " + num(r.s.max_tilt_deg, 3) + " | " +
           num(r.s.peak_effort, 3) + " | " + num(rad_to_rpm(r.s.min_rotor_speed), 4) + " - " +
           num(rad_to_rpm(r.s.max_rotor_speed), 4) + " | " + (r.s.realizable ? "yes" : "**no**") +
           " |\n";
  }
  out +=
      "\nUnder eq. (26)'s spin signs as written (`vehicle.rotor_spin = paper`; the rows above use the "
      "physical pairing, the default): the same flights, with the reported torque of eq. (69) "
      "changed in its `h x W` and `hdot` terms.\n\n"
      "| scenario | peak effort (rad/s^2), physical / paper | integrated effort (rad/s), physical / "
      "paper | rotor speed (rpm), physical | rotor speed (rpm), paper |\n|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    out += "| " + r.sc.name + " | " + num(r.s.peak_effort, 4) + " / " + num(r.eq26.peak_effort, 4) +
           " | " + num(r.s.integrated_effort, 4) + " / " + num(r.eq26.integrated_effort, 4) + " | " +
           num(rad_to_rpm(r.s.min_rotor_speed), 5) + " - " + num(rad_to_rpm(r.s.max_rotor_speed), 5) +
           " | " + num(rad_to_rpm(r.eq26.min_rotor_speed), 5) + " - " +
           num(rad_to_rpm(r.eq26.max_rotor_speed), 5) + " |\n";
  }
  return out;
}

/// Run a figure script of studies/plots (figure_scripts.hpp) with /usr/bin/python3; what it prints
/// goes to stderr with the progress (stdout keeps the one summary line), nothing with --quiet.
/// Throws, naming the script, if it fails.
void run_plot(const std::string& script, const std::vector<std::string>& args, bool quiet) {
  cli::run_figure_script(script, args, quiet ? nullptr : &std::cerr, " (--no-figures skips the figures)");
}

/// The studies of the report: each a `varp` command line (argv after "varp") as a user would type
/// it, an output directory under --out, its figure script (run as `plot DIR --png-out DIR`: the
/// figures beside the study's files, where the report links them; "" for none) and
/// the command line of its --quick variant (empty: the same). Both lines are written out in full,
/// so what a study's manifest records is what this table says. Full sizes fit in a few minutes on
/// 2 cores; --quick (the report test) in seconds. Adding a study is one entry; report.py gets one
/// section for it.
struct ReproStudy {
  std::vector<std::string> full;
  std::string dir;
  int (*run)(const std::vector<std::string>&);
  std::string plot;
  std::vector<std::string> quick = {};
  const std::vector<std::string>& args(bool shrunk) const { return shrunk && !quick.empty() ? quick : full; }
};

const std::vector<ReproStudy>& reproduce_studies() {
  using V = std::vector<std::string>;
  const V optimize_quick{"--scenarios=horizontal", "--budget=6", "--pareto=2", "--pareto-budget=3",
                         "--validate=2"};
  const auto cat = [](V a, const V& b) { a.insert(a.end(), b.begin(), b.end()); return a; };
  static const std::vector<ReproStudy> list{
      {{"converge", "--problem", "rigid-body", "--init.omega=1,0.5,2", "--init.rotvec=0.3,-0.2,0.1",
        "--sim.tf=2"},
       "converge-rigid-body", cli::converge_command, "plot_converge.py"},
      {{"converge", "--scenario", "impulse-double", "--sim.tf=12", "--disturbance.duration=0.05",
        "--init.rotvec=0.2,-0.3,0.4", "--init.omega=0.3,-0.2,0.1"},
       "converge-flight", cli::converge_command, "plot_converge.py"},
      {{"stability", "--scenario", "horizontal", "--analyses", "hover,drag,dt,floor,rate"}, "stability",
       cli::stability_command, "plot_stability.py",
       {"stability", "--scenario", "horizontal", "--analyses", "hover,drag,dt,floor,rate", "--drag-sweep=0:0.2:11",
        "--floor-points=3", "--rate-rel=0.05"}},
      // The largest stable control period on the rotors plant (the motors' lag in the loop).
      {{"stability", "--scenario", "horizontal", "--controller.plant=rotors", "--analyses", "hover,rate"},
       "stability-rotors", cli::stability_command, "plot_stability.py",
       {"stability", "--scenario", "horizontal", "--controller.plant=rotors", "--analyses", "hover,rate",
        "--rate-rel=0.05"}},
      {{"stability", "--scenario", "horizontal", "--gains.C1=2", "--gains.C2=0.005", "--analyses", "hover,drag"},
       "stability-soft-gains", cli::stability_command, "plot_stability.py",
       {"stability", "--scenario", "horizontal", "--gains.C1=2", "--gains.C2=0.005", "--analyses",
        "hover,drag", "--drag-sweep=0:0.2:11"}},
      {{"stability", "--scenario", "horizontal", "--analyses", "gains,basin"}, "stability-maps",
       cli::stability_command, "plot_stability.py",
       {"stability", "--scenario", "horizontal", "--analyses", "gains,basin", "--x=gains.C1=1:8:4",
        "--y=gains.C2=0.005:0.05:4", "--tilt=0:80:4", "--omega=0:2:3"}},
      {{"montecarlo", "--scenario", "horizontal-random", "--samples", "1000"}, "montecarlo",
       cli::montecarlo_command, "plot_montecarlo.py",
       {"montecarlo", "--scenario", "horizontal-random", "--samples=40"}},
      {{"compare", "--scenarios", "horizontal,vertical-random,impulse-single", "--montecarlo", "20",
        "--trajectories"},
       "compare", cli::compare_command, "plot_compare.py",
       {"compare", "--scenarios=horizontal", "--montecarlo=4", "--trajectories"}},
      // Gains optimised over the whole catalog on both plants (docs/studies/optimize.md): the optimum
      // under rotor limits and motor lag against the paper's idealised loop.
      {{"optimize", "--budget", "600", "--pareto", "5", "--validate", "50"},
       "optimize-ideal", cli::optimize_command, "plot_optimize.py", cat({"optimize"}, optimize_quick)},
      {{"optimize", "--controller.plant=rotors", "--budget", "600", "--pareto", "5", "--validate", "50"},
       "optimize-rotors", cli::optimize_command, "plot_optimize.py",
       cat({"optimize", "--controller.plant=rotors"}, optimize_quick)},
      // The same problem (objective, constraints, scenarios, budget, seed) for the two laws that
      // feed the velocity back: what that buys against the paper's drag-limited floor.
      {{"optimize", "--controller.plant=rotors", "--controller.law=double-varp-damped", "--budget", "600", "--pareto",
        "5", "--validate", "50"},
       "optimize-rotors-damped", cli::optimize_command, "plot_optimize.py",
       cat({"optimize", "--controller.plant=rotors", "--controller.law=double-varp-damped"}, optimize_quick)},
      {{"optimize", "--controller.plant=rotors", "--controller.law=geometric-se3", "--budget", "600", "--pareto", "5",
        "--validate", "50"},
       "optimize-rotors-se3", cli::optimize_command, "plot_optimize.py",
       cat({"optimize", "--controller.plant=rotors", "--controller.law=geometric-se3"}, optimize_quick)},
      // Robust gains of the paper's law: the worst case over 8 seeded vehicle mismatches, with the
      // smooth itae measure (a mass error leaves a steady height offset: mismatched flights rarely
      // settle within 5 cm, docs/studies/optimize.md).
      {{"optimize", "--controller.plant=rotors", "--scenarios", "above,below,horizontal,impulse-single", "--robust",
        "8", "--time-measure", "itae", "--budget", "500", "--validate", "20"},
       "optimize-rotors-robust", cli::optimize_command, "plot_optimize.py",
       {"optimize", "--controller.plant=rotors", "--scenarios=horizontal", "--robust=2", "--time-measure=itae",
        "--budget=6", "--validate=2"}},
  };
  return list;
}

/// The constrained gain search of the obstacle section (docs/obstacles.md) for `law`: the
/// repulsion and the gains (but the Gaussian width l2, with which a search would switch the
/// attraction off far from the target and so never meet a sphere) on the obstacle scenarios and
/// 120 random fields, with a 0.1 m clearance constraint, from the scenarios' repulsion; validated
/// on 200 held-out fields. `extra`: the law's own gain (l1 for the paper's law, kv for the damped).
std::vector<std::string> obstacle_optimize(const std::string& law, const std::string& extra, bool quick) {
  std::vector<std::string> a{"optimize", "--controller.law=" + law, "--scenarios",
                             quick ? "obstacle-between" : "obstacle-between,obstacle-slalom,obstacle-gap",
                             "--random", quick ? "2" : "120", "--random-scenario", "obstacle-field", "--validate",
                             quick ? "4" : "200", "--min-clearance", "0.1", "--obstacles.Cr=0.4", "--obstacles.lr=0.2",
                             "--params", "obstacles.Cr=0.1:2,obstacles.lr=0.1:0.5,gains.C1,gains.C2,gains.Ceta,gains.mu," + extra,
                             "--budget", quick ? "6" : "600", "--sensitivities", "off"};
  return a;
}

/// The sampled-data and wind studies (docs/sampled-data.md, docs/wind.md): for each law on the
/// rotors plant, a Monte Carlo over the control rate, over the delay at 200 Hz, over the mean wind
/// and over the turbulence level (montecarlo --vary, the same seeds at every level).
std::vector<ReproStudy> sampled_data_studies() {
  using V = std::vector<std::string>;
  struct Axis {
    std::string dir, vary, quick_vary;
    V fixed;
    std::string samples;
  };
  const std::vector<Axis> axes{
      {"sampled-rate", "controller.rate=5;10;20;50;100;200;500;1000", "controller.rate=50;1000", {}, "40"},
      {"sampled-delay", "controller.delay=0;0.005;0.01;0.02;0.04;0.08", "controller.delay=0;0.02",
       {"--controller.rate=200"}, "30"},
      {"wind-mean", "wind.mean=0,0,0;0.5,0,0;1,0,0;2,0,0;4,0,0;6,0,0", "wind.mean=0,0,0;2,0,0", {}, "30"},
      {"wind-turbulence", "wind.turbulence=none;light;moderate;severe", "wind.turbulence=none;severe",
       {}, "30"},
  };
  std::vector<ReproStudy> list;
  for (const char* law : {"double-varp", "double-varp-damped", "geometric-se3"})
    for (const Axis& a : axes) {
      V full{"montecarlo", "--scenario", "horizontal-random", "--controller.plant=rotors",
             std::string("--controller.law=") + law, "--sim.dt=0.001"};
      full.insert(full.end(), a.fixed.begin(), a.fixed.end());
      V quick = full;
      full.insert(full.end(), {"--samples", a.samples, "--vary", a.vary});
      quick.insert(quick.end(), {"--sim.tf=20", "--samples=2", "--vary", a.quick_vary});
      list.push_back({full, a.dir + "-" + law, cli::montecarlo_command, "", quick});
    }
  return list;
}

/// The names of the obstacle catalog (obstacle_catalog()), comma-separated.
std::string obstacle_scenario_list() {
  std::string s;
  for (const auto& sc : obstacle_catalog()) s += (s.empty() ? "" : ",") + sc.name;
  return s;
}

/// The obstacle studies (docs/obstacles.md): every law on the obstacle scenarios, the trap map of
/// obstacle-trap, the random-field rates of each law, and a gain search under a clearance
/// constraint validated on held-out random fields.
std::vector<ReproStudy> obstacle_studies() {
  using V = std::vector<std::string>;
  std::vector<ReproStudy> list{
      {{"compare", "--scenarios", obstacle_scenario_list(), "--montecarlo", "0", "--trajectories"},
       "obstacles-compare", cli::compare_command, "plot_compare.py",
       {"compare", "--scenarios=obstacle-between,obstacle-trap", "--montecarlo=0", "--trajectories"}},
      {{"stability", "--scenario", "obstacle-trap", "--analyses", "traps"}, "obstacles-traps",
       cli::stability_command, "plot_stability.py",
       {"stability", "--scenario", "obstacle-trap", "--analyses", "traps", "--trap-grid=5", "--trap-yaws=4"}},
  };
  for (const char* law : {"double-varp", "double-varp-damped", "geometric-se3"}) {
    const V full{"montecarlo", "--scenario", "obstacle-field", std::string("--controller.law=") + law,
                 "--samples", "1000"};
    V quick(full.begin(), full.end() - 2);
    quick.push_back("--samples=20");
    list.push_back({full, std::string("obstacles-field-") + law, cli::montecarlo_command, "plot_montecarlo.py", quick});
  }
  for (const auto& [law, extra, dir] : {std::tuple{"double-varp-damped", "gains.kv", "obstacles-optimize-damped"},
                                         std::tuple{"double-varp", "gains.l1", "obstacles-optimize"}})
    list.push_back({obstacle_optimize(law, extra, false), dir, cli::optimize_command, "plot_optimize.py",
                    obstacle_optimize(law, extra, true)});
  return list;
}

/// Every study of the report, in order: reproduce_studies(), sampled_data_studies(), then
/// obstacle_studies().
const std::vector<ReproStudy>& all_studies() {
  static const std::vector<ReproStudy> all = [] {
    std::vector<ReproStudy> a = reproduce_studies();
    for (auto& s : sampled_data_studies()) a.push_back(std::move(s));
    for (auto& s : obstacle_studies()) a.push_back(std::move(s));
    return a;
  }();
  return all;
}

/// The command line a study's manifest records (cli::invocation) while it runs; the one before
/// is back when the study returns or throws.
class ScopedInvocation {
 public:
  explicit ScopedInvocation(const std::vector<std::string>& argv) : saved_(cli::invocation()) { set(argv); }
  ~ScopedInvocation() { set(saved_); }
  ScopedInvocation(const ScopedInvocation&) = delete;
  ScopedInvocation& operator=(const ScopedInvocation&) = delete;

 private:
  static void set(const std::vector<std::string>& argv) {
    std::vector<const char*> c;
    for (const auto& x : argv) c.push_back(x.c_str());
    cli::set_invocation(static_cast<int>(c.size()), c.data());
  }
  std::vector<std::string> saved_;
};

/// Which catalog a set of flights comes from: the paper's (summary tables with eq. (26)'s spin
/// signs beside) or the obstacle scenarios (tables of clearance and outcome).
enum class FlightSet { paper, obstacles };

/// Fly the chosen scenarios into dir (a varp output, committed when complete): one flight
/// directory each, summary.csv, summary.md, manifest.json and, with figures, their plots.
void write_flights(const fs::path& dir, std::vector<Row>& rows, const cli::RunCommand& cmd, bool figures,
                   FlightSet set) {
  OutputDir paper(dir);
  for (auto& r : rows) {
    r.s = engine::write_flight(paper.path() / r.sc.name, r.cfg, cmd.run_record());
    if (set == FlightSet::paper) r.eq26 = run_flight(with_eq26_spins(r.cfg));
    if (!cmd.quiet())
      std::cerr << "  " << r.sc.name << ": " << to_string(r.s.status) << ", time to target "
                << num(r.s.time_to_target) << "\n";
  }
  const bool ours = set == FlightSet::obstacles;
  write_file_atomic(paper.path() / "summary.csv", ours ? obstacle_summary_csv(rows) : summary_csv(rows));
  write_file_atomic(paper.path() / "summary.md", ours ? obstacle_summary_md(rows) : summary_md(rows));
  JsonWriter j;
  j.begin_object().key("tool").value("varp").key("version").value(VARP_VERSION);
  j.key("command").value(text::shell_join(cli::invocation())).key("utc").value(utc_timestamp());
  j.key("scenarios").begin_array(true);
  for (const auto& r : rows) j.value(r.sc.name);
  j.end_array().end_object();
  write_file_atomic(paper.path() / "manifest.json", j.str());
  if (figures) run_plot("plot_flight.py", {"--all", paper.path().string(), "--png-out", paper.path().string()}, cmd.quiet());
  paper.commit();
}

/// Run study st with `--out dir`. Its manifest records the command a user would type, with
/// `--out shown` (the directory it ends up in), not the temporary tree it is written in.
void run_study(const ReproStudy& st, bool quick, const fs::path& dir, const fs::path& shown, bool quiet) {
  const auto command = [&](const fs::path& out) {
    std::vector<std::string> c = st.args(quick);
    c.insert(c.end(), {"--out", out.string(), "--quiet"});
    return c;
  };
  const std::vector<std::string> sub = command(dir), user = command(shown);
  if (!quiet) std::cerr << "  varp " << text::shell_join(user) << "\n";
  std::vector<std::string> argv{"varp"};
  argv.insert(argv.end(), user.begin(), user.end());
  int rc = 0;
  {
    const ScopedInvocation as_typed(argv);
    rc = st.run({sub.begin() + 1, sub.end()});
  }
  if (rc != cli::exit_ok)
    throw std::runtime_error("the study 'varp " + text::shell_join(user) + "' failed (exit " +
                             std::to_string(rc) + ")");
}

/// Refuse, before any flight, an entry of out that the run would have to replace but must not (a
/// file or a directory that is not a varp output where an output directory goes).
void check_entries(const fs::path& out, bool studies) {
  OutputDir::check(out / "paper");
  if (!studies) return;
  OutputDir::check(out / "obstacles");
  for (const auto& st : all_studies()) OutputDir::check(out / st.dir);
}

}  // namespace

// What a run guarantees: OUT is updated as a whole. Everything (OUT/paper, every study directory,
// the figures, OUT/README.md) is built in one temporary tree beside OUT (OutputTree,
// `OUT.tmp-<pid>`) and only moved into OUT once complete, entry by entry, each by a rename. So a
// run that fails, or is killed (even by SIGKILL) before that last step, leaves OUT exactly as it
// was; one killed during the renames (microseconds) is finished by the next run, which also
// removes the temporary tree a killed run left. Entries of OUT that the run does not write (OUT/bench
// from scripts/bench.sh, study directories under --no-studies) stay as they are, and the report
// sees them. A killed run's studies are not resumed: their logs lived in its temporary tree.
namespace cli {

int reproduce_command(const std::vector<std::string>& args) {
  return cli::guarded("reproduce", [&]() -> int {
    cli::RunCommand cmd("reproduce", "[--out DIR] [options]",
                        "Reproduce the paper's experiments: every catalog scenario (varp scenarios) is "
                        "flown and written to\nDIR/paper/<scenario>/ like `varp simulate`, with "
                        "DIR/paper/summary.csv and DIR/paper/summary.md; then the studies (convergence, "
                        "stability,\nMonte Carlo, controller comparison, obstacles) into DIR/<study>/, their figures, "
                        "and the report DIR/README.md.\nParameter flags and --config apply to every "
                        "scenario of the paper's catalog, after its own defaults (the studies and the "
                        "obstacle scenarios in DIR/obstacles/ fly as listed). DIR is updated as a whole: everything\nis "
                        "built beside it (DIR.tmp-<pid>) and moved in at the end; other entries of DIR "
                        "are kept.",
                        cli::ScenarioOption::not_offered);
    cmd.own_options().add_options()
        ("scenarios", cli::po::value<std::string>(),
         "comma-separated subset of the catalog (default: all, in the paper's order)")
        ("no-studies", cli::po::bool_switch(), "only the catalog (no convergence, stability, Monte Carlo)")
        ("no-figures", cli::po::bool_switch(), "no figures and no report (no Python needed)")
        ("quick", cli::po::bool_switch(),
         "shrunk studies (fewer samples and grid points; seconds instead of minutes), for tests");
    if (!cmd.parse(args)) return cli::exit_ok;
    const fs::path out = cmd.out().value_or(fs::path("results"));

    std::vector<Scenario> chosen;
    if (cmd.vm().count("scenarios")) {
      for (const auto& n : text::split_list(cmd.vm()["scenarios"].as<std::string>())) {
        Config probe;
        apply_scenario(probe, n);  // throws for an unknown name
        for (const auto& s : scenario_catalog())
          if (s.name == n) chosen.push_back(s);
      }
      if (chosen.empty()) throw ConfigError("--scenarios: no scenario given");
    } else {
      chosen = scenario_catalog();
    }

    // Configure and validate everything before writing anything.
    const auto configured = [&](const std::vector<Scenario>& scenarios, bool overridden) {
      std::vector<Row> rows;
      for (const auto& sc : scenarios) {
        Row r{sc, Config{}, Summary{}, Summary{}};
        apply_scenario(r.cfg, sc.name);
        if (overridden) cli::apply_overrides(r.cfg, cmd.vm());
        validate(r.cfg);
        rows.push_back(std::move(r));
      }
      return rows;
    };
    std::vector<Row> rows = configured(chosen, true);
    const bool figures = !cmd.vm()["no-figures"].as<bool>();
    const bool studies = !cmd.vm()["no-studies"].as<bool>();
    const bool quick = cmd.vm()["quick"].as<bool>();
    // The obstacle scenarios go with the studies (beyond the paper), and like the studies they fly
    // as the catalog defines them, without the parameter flags; a stall or a collision there is a
    // finding, not a failed reproduction.
    std::vector<Row> obstacle_rows = studies ? configured(obstacle_catalog(), false) : std::vector<Row>{};

    if (cmd.check_only()) {
      check_entries(out, studies);
      return cmd.report_check();
    }
    OutputTree tree(out);
    check_entries(tree.final_path(), studies);
    write_flights(tree.path() / "paper", rows, cmd, figures, FlightSet::paper);
    if (studies) {
      write_flights(tree.path() / "obstacles", obstacle_rows, cmd, figures, FlightSet::obstacles);
      for (const auto& st : all_studies()) {
        run_study(st, quick, tree.path() / st.dir, out / st.dir, cmd.quiet());
        const std::string dir = (tree.path() / st.dir).string();
        if (figures && !st.plot.empty()) run_plot(st.plot, {dir, "--png-out", dir}, cmd.quiet());
      }
    }
    if (studies && figures) {
      // The three laws' Pareto fronts in one figure, beside the paper's law's run.
      std::vector<std::string> laws;
      for (const char* dir : {"optimize-rotors", "optimize-rotors-damped", "optimize-rotors-se3"})
        laws.push_back((tree.path() / dir).string());
      laws.insert(laws.end(), {"--png-out", (tree.path() / "optimize-rotors").string()});
      run_plot("plot_optimize_laws.py", laws, cmd.quiet());
      // Each sampled-data and wind axis: the three laws in one figure, in the paper's law's run.
      for (const char* axis : {"sampled-rate", "sampled-delay", "wind-mean", "wind-turbulence"}) {
        std::vector<std::string> dirs;
        for (const char* law : {"double-varp", "double-varp-damped", "geometric-se3"})
          dirs.push_back((tree.path() / (std::string(axis) + "-" + law)).string());
        dirs.insert(dirs.end(), {"--png-out", (tree.path() / (std::string(axis) + "-double-varp")).string(),
                                 "--name", "levels_laws.png"});
        run_plot("plot_levels.py", dirs, cmd.quiet());
      }
    }
    if (figures) {
      tree.link_other_entries();  // the report covers OUT as it will be, bench/ included
      run_plot("report.py", {tree.path().string()}, cmd.quiet());
    }
    tree.commit();

    int failed = 0;
    for (const auto& r : rows) failed += r.s.status != FlightStatus::ok;
    if (!cmd.quiet())
      std::cout << "reproduced " << text::count(rows.size(), "scenario") << " into " << (out / "paper").string()
                << (failed ? " (" + std::to_string(failed) + " stopped early)" : "") << "\n";
    return failed ? cli::exit_flight_stopped : cli::exit_ok;
  });
}

}  // namespace cli

}  // namespace varp
