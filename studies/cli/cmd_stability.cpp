// `varp stability`: flags -> StabilityOptions, run_stability, write_stability, the summary lines.
#include <iostream>

#include "command.hpp"
#include "commands.hpp"
#include "study_options.hpp"
#include "varp/sim/catalog.hpp"
#include "varp/sim/parameters.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/studies/stability/stability.hpp"

namespace varp::cli {

namespace {

constexpr const char* kStabilityAbout =
    "Stability of the double-VARP closed loop. Analyses (--analyses, default hover,drag,dt), each\n"
    "writing its files into --out DIR (with config.ini and manifest.json):\n"
    "  hover  closed-loop Jacobian at the hover equilibrium (R = I, W = 0, q = q_t, v = 0) by central\n"
    "         finite differences in local coordinates delta = (dtheta, dW, dq, dv), R = Exp(dtheta),\n"
    "         for every controller variant; eigenvalues, modes, spectral abscissa: hover.json\n"
    "  drag   spectral abscissa for isotropic drag Gamma = gamma I over --drag-sweep, plus the\n"
    "         configured vehicle.drag; the zero crossing bisected to 1e-6: drag_sweep.csv,\n"
    "         drag_crossing.json\n"
    "  dt     largest stable step of every fixed-step scheme (--schemes): a step passes if the flight\n"
    "         ends with status ok, settled (time_to_target set), and its final position is within\n"
    "         --dt-tol of a reference flight (rkmk4 at sim.dt/16); from sim.dt, doubled until it fails\n"
    "         (at most --dt-cap), then bisected to a relative bracket width --dt-rel: max_dt.csv\n"
    "         (adaptive schemes: n/a). Impulses last disturbance.duration, or sim.dt of the base.\n"
    "         The continuous law's: a sampled base (controller.rate > 0) is refused\n"
    "  gains  grid over two numeric parameters --x, --y, per variant: gain_map.csv\n"
    "  basin  grid of initial tilt (deg, about the world x axis) x angular speed (rad/s, about body\n"
    "         x, the tilt axis) x yaw (deg): R0 = Exp(yaw e_z) Exp(tilt e_x), W0 = omega e_x;\n"
    "         success = status ok, settled and realizable: basin.csv\n"
    "  floor  the drag-limited settling floor of the paper's law: its slowest hover mode in closed\n"
    "         form, best over the optimiser's gain box per channel (near -Gamma/(2M)), and over the\n"
    "         planes (C1, mu) and (C2, l2) with the base flight flown at every point; the base\n"
    "         flight's floor ln(d0/tol)/|rate| (a linear estimate): floor.json, floor_grid.csv\n"
    "  rate   largest stable control period T (controller.rate = 1/T, zero-order hold) per variant,\n"
    "         with no delay, one period of delay and the configured controller.delay (if set):\n"
    "         bisected on flights (rkmk4 at sim.dt = T/ceil(T/--rate-dt); a flight passes if it ends\n"
    "         ok and its distance to the target and each body rate peak lower over the last quarter\n"
    "         of sim.tf than over the quarter before), from sim.dt doubled up to --rate-cap\n"
    "         then bisected to --rate-rel; beside it the period where the sampled-data linearisation\n"
    "         at hover has spectral radius 1: rate.csv. Noiseless flights in still air, as the\n"
    "         linearisation: a base with sensor.* noise or wind.* is refused\n"
    "  traps  the outcome (reached, trapped, collision, other; inside = a start inside an obstacle,\n"
    "         not flown) of the base flight from each start of a --trap-grid N x N grid in the\n"
    "         horizontal plane of init.q (a square of side --trap-span centred on it), and from\n"
    "         --trap-yaws K initial yaws in [-180, 180) deg at init.q: traps.csv, traps_yaw.csv.\n"
    "         Needs spheres: obstacles.spheres or obstacles.random_count (e.g. --scenario obstacle-trap)\n"
    "Variants (--variants): the paper's law (double-varp/world, the default with double-varp/body),\n"
    "double-varp-damped, so3-varp-full, geometric-se3, or all; each on controller.plant (the rotors\n"
    "plant with vehicle.motor_tau > 0 adds the 4 motor speeds to delta, so3-varp-full its reference\n"
    "system's 6 states). A spectral abscissa within 1e-6 of 0 counts as marginal (no crossing).\n"
    "Without --scenario the base configuration is the scenario 'horizontal' (a flight 4 m sideways),\n"
    "as for every command, so that the flights of dt, gains and basin go somewhere.\n"
    "Results do not depend on --jobs or the MPI rank count; an interrupted run resumes.";

void add_stability_options(po::options_description& o) {
  o.add_options()
      ("analyses", po::value<std::string>()->default_value("hover,drag,dt")->value_name("LIST"),
       "analyses to run: hover, drag, dt, gains, basin, floor, rate, traps (comma-separated)")
      ("variants", po::value<std::string>()->default_value("")->value_name("LIST"),
       "controller variants for hover, drag, gains, basin and rate, comma-separated: double-varp/world, "
       "double-varp/body, double-varp-damped, so3-varp-full, geometric-se3, or all (default: "
       "double-varp/world,double-varp/body)")
      ("fd-step", po::value<double>()->default_value(kJacobianStep, "1e-05")->value_name("H"),
       "hover, drag: finite-difference step of the Jacobian")
      ("drag-sweep", po::value<std::string>()->default_value("0:0.2:41")->value_name("LO:HI:N"),
       "drag: isotropic drag values gamma (kg/s), N points")
      ("schemes", po::value<std::string>()->default_value("")->value_name("LIST"),
       "dt: schemes to study (default: every scheme)")
      ("dt-tol", po::value<double>()->default_value(0.05, "0.05")->value_name("M"),
       "dt: largest distance (m) of the final position from the reference flight's")
      ("dt-cap", po::value<double>()->default_value(0.0)->value_name("S"),
       "dt: largest step tried (s); 0 = min(2 s, sim.tf/10)")
      ("dt-rel", po::value<double>()->default_value(0.01)->value_name("R"),
       "dt: bisect until (dt_unstable - dt_stable) <= R dt_stable")
      ("x", po::value<std::string>()->default_value("gains.C1=1:8:8")->value_name("PARAM=LO:HI:N"),
       "gains: first grid axis, a numeric parameter; 'PARAM=log:LO:HI:N' for geometric spacing")
      ("y", po::value<std::string>()->default_value("gains.C2=0.005:0.05:10")->value_name("PARAM=LO:HI:N"),
       "gains: second grid axis")
      ("x-log", po::bool_switch()->default_value(false), "gains: geometric spacing along --x")
      ("y-log", po::bool_switch()->default_value(false), "gains: geometric spacing along --y")
      ("tilt", po::value<std::string>()->default_value("0:80:9")->value_name("LO:HI:N"),
       "basin: initial tilt about the world x axis (deg)")
      ("omega", po::value<std::string>()->default_value("0:2:9")->value_name("LO:HI:N"),
       "basin: initial angular speed about body x, the tilt axis (rad/s)")
      ("yaw", po::value<std::string>()->default_value("0")->value_name("LIST"),
       "basin: initial yaw angles (deg), comma-separated")
      ("floor-points", po::value<int>()->default_value(21)->value_name("N"),
       "floor: points per axis of each gain plane, log-spaced over the search box (2 to 201)")
      ("rate-cap", po::value<double>()->default_value(0.0)->value_name("S"),
       "rate: largest control period tried (s); 0 = min(2 s, sim.tf/10)")
      ("rate-rel", po::value<double>()->default_value(0.01)->value_name("R"),
       "rate: bisect until (T_unstable - T_stable) <= R T_stable")
      ("rate-dt", po::value<double>()->default_value(0.0)->value_name("S"),
       "rate: the flights' largest integration step (s), at most sim.dt; 0 = sim.dt")
      ("trap-grid", po::value<int>()->default_value(21)->value_name("N"),
       "traps: starts per axis of the grid around init.q (1 to 201)")
      ("trap-span", po::value<double>()->default_value(4.0, "4")->value_name("M"),
       "traps: side of the square of starts, centred on init.q (m)")
      ("trap-yaws", po::value<int>()->default_value(24)->value_name("K"),
       "traps: initial yaws -180 + 360 k/K deg at init.q (1 to 360)");
  add_common_options(o);
}

/// The options as typed; the checks beyond their syntax are validate_stability's.
studies::StabilityOptions read_stability_options(const po::variables_map& vm) {
  const auto text = [&](const char* name) { return vm[name].as<std::string>(); };
  studies::StabilityOptions o;
  const CommonStudyOptions common = read_common_options(vm);
  o.seed = common.seed;
  o.analyses = studies::parse_analyses("--analyses", text("analyses"));
  o.variants = studies::parse_variants("--variants", text("variants"));
  o.fd_step = vm["fd-step"].as<double>();
  o.drag = studies::parse_sweep_range("--drag-sweep", text("drag-sweep"), false, false);
  o.schemes = studies::parse_schemes("--schemes", text("schemes"));
  o.dt_tol = vm["dt-tol"].as<double>();
  o.dt_cap = vm["dt-cap"].as<double>();
  o.dt_rel = vm["dt-rel"].as<double>();
  o.x = studies::parse_grid_axis("--x", text("x"), vm["x-log"].as<bool>());
  o.y = studies::parse_grid_axis("--y", text("y"), vm["y-log"].as<bool>());
  o.tilt = studies::parse_sweep_range("--tilt", text("tilt"), false, false);
  o.omega = studies::parse_sweep_range("--omega", text("omega"), false, false);
  o.yaw = studies::parse_number_list("--yaw", text("yaw"));
  o.floor_points = vm["floor-points"].as<int>();
  o.rate_cap = vm["rate-cap"].as<double>();
  o.rate_rel = vm["rate-rel"].as<double>();
  o.rate_dt = vm["rate-dt"].as<double>();
  o.trap_grid = vm["trap-grid"].as<int>();
  o.trap_span = vm["trap-span"].as<double>();
  o.trap_yaws = vm["trap-yaws"].as<int>();
  return o;
}

}  // namespace

int stability_command(const Args& args) {
  return guarded("stability", [&]() -> int {
    RunCommand cmd("stability", "--out DIR [--analyses hover,drag,dt,gains,basin,floor,rate,traps] [options]", kStabilityAbout);
    add_stability_options(cmd.own_options());
    if (!cmd.parse(args)) return exit_ok;
    const Config& base = cmd.config();
    validate(base);
    const std::filesystem::path out = cmd.require_out();
    const studies::StabilityOptions o = read_stability_options(cmd.vm());
    studies::validate_stability(o, base);
    OutputDir::check(out);  // refuse a bad --out before any flight
    if (cmd.check_only()) return cmd.report_check();

    engine::Context ctx(read_common_options(cmd.vm()).jobs, !cmd.quiet());
    ctx.resume_in(out);
    const studies::StabilityResult r = studies::run_stability(o, base, ctx);
    if (ctx.is_root()) {
      studies::write_stability(r, cmd.run_record(), out);
      if (!cmd.quiet()) {
        for (const auto& line : studies::stability_summary(r)) std::cout << line << "\n";
        // The directory as OutputDir names it ("DIR/" is DIR).
        std::cout << "wrote " << (out.has_filename() ? out : out.parent_path()).string() << "\n";
      }
    }
    ctx.finish();
    return exit_ok;
  });
}

}  // namespace varp::cli
