// `varp converge`: the error of each scheme against a reference solution over a dt sequence
// (fixed-step schemes) or a tolerance sequence (adaptive and SUNDIALS schemes), the estimated
// orders, invariants, and work-precision.
//
// Problems (--problem):
//  - flight: the configured double-VARP flight (eq. 68 with its targets and impulses) on [0, sim.tf];
//    references: arkode-v8-expc at rtol 1e-13 (primary) and rkmk4 at a quarter of the finest dt
//    (secondary); their difference is the reference's own accuracy estimate.
//  - rigid-body: the torque-free axisymmetric body of NOTES.md with J = (Jx, Jy, Jz) of the
//    vehicle, R0 = Exp(init.rotvec), W0 = init.omega; reference: the closed form (primary) and
//    arkode-v8-expc at rtol 1e-13 (secondary).
//  - so3-varp: the pure SO(3)-VARP of eq. (16) with alpha = 0, an attractive attitude I
//    (C_a = gains.C1, l_a = 1) and a repulsive one Exp(pi/2 e_x) (C_r = 0.5, l_r = 0.5), mu =
//    gains.mu, R0 = Exp(init.rotvec), W0 = init.omega; references as for flight. Its Lyapunov
//    energy drift E(T) - E(0) + 2 mu int |W|^2 dt (0 for the exact flow) is reported.
// Error = |Log(R_ref^T R)| + |x - x_ref| at the final time (x = W for the SO(3) problems,
// (W, q, v) for the flight).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

#include "cli.hpp"
#include "flight.hpp"
#include "output.hpp"
#include "params.hpp"
#include "studies.hpp"
#include "study.hpp"
#include "varp/integrators/order_fit.hpp"
#include "varp/integrators/registry.hpp"
#include "varp/rigid_body.hpp"
#include "varp/so3_varp_loop.hpp"

namespace varp {

namespace fs = std::filesystem;

namespace {

struct RunOut {
  double error = 0.0;
  double orth_defect = 0.0;  // max ||R^T R - I||_F along the run
  double energy_drift = std::nan("");
  IntegratorStats stats;
  double wall_s = 0.0;  // median over repeats
  std::string failure;  // non-empty if the scheme failed
};

template <int N>
double state_error(const LieState<N>& a, const LieState<N>& b) {
  return so3::Log(a.R.transpose() * b.R).norm() + (a.x - b.x).norm();
}

/// One integration of a copy of sys0 from x0 over [0, tf], tracking the invariants.
template <class Sys>
typename Sys::state_type integrate_once(const Sys& sys0, const typename Sys::state_type& x0,
                                        double tf, const std::string& scheme,
                                        const IntegratorOptions& o, RunOut& out, bool energy) {
  Sys sys = sys0;
  typename Sys::state_type x = x0;
  double E0 = 0.0, dissip = 0.0, t_prev = 0.0, rate_prev = 0.0;
  bool first = true;
  out.orth_defect = 0.0;
  auto obs = [&](double t, const typename Sys::state_type& s) {
    out.orth_defect = std::max(out.orth_defect, so3::orthogonality_defect(s.R));
    if constexpr (requires { sys.energy(s); sys.energy_rate(s); }) {
      if (energy) {
        const double r = sys.energy_rate(s);
        if (first) E0 = sys.energy(s);
        else dissip += 0.5 * (r + rate_prev) * (t - t_prev);
        rate_prev = r;
      }
    }
    t_prev = t;
    first = false;
    return true;
  };
  out.stats = run_scheme(scheme, sys, x, 0.0, tf, o, obs);
  if constexpr (requires { sys.energy(x); }) {
    if (energy) out.energy_drift = sys.energy(x) - E0 - dissip;
  }
  return x;
}

/// A problem: the system, the initial state, the final time and its references.
template <class Sys>
struct Problem {
  Sys sys;
  typename Sys::state_type x0;
  double tf = 0.0;
  bool energy = false;
  std::optional<typename Sys::state_type> exact;  // closed form at tf, if known
};

IntegratorOptions tight_options(const IntegratorOptions& base) {
  IntegratorOptions o = base;
  o.rtol = 1e-13;
  o.atol = 1e-14;
  o.dt = 1e-3;
  return o;
}

struct SchemeRun {
  std::string scheme;
  bool adaptive = false;
  double h = 0.0;  // dt or tol
};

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

/// Asymptotic range: the points above the error floor, dropping the coarsest while the fit is
/// poor (residual > 0.05) and more than three remain.
struct OrderEstimate {
  std::optional<SlopeFit> fit;
  double h_min = 0.0, h_max = 0.0;
  std::string note;
};

OrderEstimate estimate_order(std::vector<std::pair<double, double>> pts, double floor) {
  OrderEstimate est;
  std::sort(pts.begin(), pts.end(), [](auto& a, auto& b) { return a.first > b.first; });
  std::vector<double> h, e;
  for (const auto& [hh, ee] : pts)
    if (std::isfinite(ee) && ee > floor) {
      h.push_back(hh);
      e.push_back(ee);
    }
  if (h.size() < 2) {
    est.note = "fewer than two errors above the floor " + format_number(floor);
    return est;
  }
  SlopeFit f = fit_loglog(h, e);
  while (h.size() > 3 && f.residual > 0.05) {
    h.erase(h.begin());
    e.erase(e.begin());
    f = fit_loglog(h, e);
  }
  est.fit = f;
  est.h_max = h.front();
  est.h_min = h.back();
  return est;
}

/// log-log interpolation of cost at error `target` on the (error, cost) curve.
std::optional<double> cost_at(std::vector<std::pair<double, double>> err_cost, double target) {
  std::sort(err_cost.begin(), err_cost.end());  // by error, ascending
  for (std::size_t i = 0; i + 1 < err_cost.size(); ++i) {
    const auto [e0, c0] = err_cost[i];
    const auto [e1, c1] = err_cost[i + 1];
    if (e0 <= target && target <= e1 && e0 > 0.0 && c0 > 0.0 && c1 > 0.0) {
      if (e1 == e0) return c0;
      const double s = (std::log(target) - std::log(e0)) / (std::log(e1) - std::log(e0));
      return std::exp(std::log(c0) + s * (std::log(c1) - std::log(c0)));
    }
  }
  if (!err_cost.empty() && err_cost.front().first <= target && err_cost.size() == 1)
    return err_cost.front().second;
  return std::nullopt;
}

/// Whether the problem's initial state is an equilibrium that nothing disturbs (the field is 0 at
/// t = 0 and the system has no events): every scheme is then exact, every error 0 and no order can
/// be measured.
template <class Sys>
bool starts_at_equilibrium(const Problem<Sys>& P) {
  typename Sys::deriv_type d;
  P.sys(P.x0, 0.0, d);
  if constexpr (requires { P.sys.next_event(0.0); })
    if (std::isfinite(P.sys.next_event(0.0))) return false;
  if constexpr (requires { P.sys.targets; })
    if (P.sys.targets.size() > 1) return false;
  return d.xi.isZero(0.0) && d.x.isZero(0.0);
}

/// The options that move a problem off its equilibrium, for the refusal message.
std::string equilibrium_hint(const std::string& problem) {
  if (problem == "rigid-body") return "give the body an angular velocity (--init.omega=WX,WY,WZ)";
  if (problem == "so3-varp") return "start away from the attractive attitude (--init.rotvec, --init.omega)";
  return "pass --scenario NAME ('varp scenarios' lists them), a --config file, or move the start or the "
         "target (--init.q, --target.q)";
}

template <class Sys>
int run_problem(cli::RunCommand& cmd, const std::string& problem_name, const Problem<Sys>& P,
                const study::CommonStudyOptions& co) {
  if (starts_at_equilibrium(P))
    throw ConfigError("--problem " + problem_name +
                      ": the initial state is an equilibrium (the vector field is 0 at t = 0 and nothing "
                      "changes it later), so every scheme is exact and no order can be measured; " +
                      equilibrium_hint(problem_name));
  const Config& cfg = cmd.config();
  const auto& vm = cmd.vm();
  std::vector<std::string> schemes =
      vm.count("schemes") ? parse_names(vm["schemes"].as<std::string>()) : default_study_schemes();
  for (const auto& s : schemes)
    if (std::find(scheme_names().begin(), scheme_names().end(), s) == scheme_names().end()) {
      std::string valid;
      for (const auto& n : scheme_names()) valid += (valid.empty() ? "" : ", ") + n;
      throw ConfigError("--schemes: unknown scheme '" + s + "' (valid: " + valid + ")");
    }
  const std::vector<double> dts = parse_doubles("--dts", vm["dts"].as<std::string>());
  const std::vector<double> tols = parse_doubles("--tols", vm["tols"].as<std::string>());
  const int repeats = vm["repeats"].as<int>();
  if (repeats < 1) throw ConfigError("--repeats: must be at least 1");
  for (double dt : dts)
    if (dt > P.tf) throw ConfigError("--dts: step " + format_number(dt) + " exceeds the final time " + format_number(P.tf));

  IntegratorOptions base;
  base.dt = cfg.sim.dt;
  base.rtol = cfg.sim.rtol;
  base.atol = cfg.sim.atol;
  base.dt_max = cfg.sim.dt_max;
  base.dt_min = cfg.sim.dt_min;
  base.psi_max = cfg.sim.psi_max;

  // References.
  const double dt_fine = *std::min_element(dts.begin(), dts.end()) / 4.0;
  RunOut scratch;
  IntegratorOptions fine = base;
  fine.dt = dt_fine;
  typename Sys::state_type ref_primary, ref_secondary;
  std::string primary_name, secondary_name;
  const auto v8 = integrate_once(P.sys, P.x0, P.tf, "arkode-v8-expc", tight_options(base), scratch, false);
  if (P.exact) {
    ref_primary = *P.exact;
    primary_name = "closed form (NOTES.md)";
    ref_secondary = v8;
    secondary_name = "arkode-v8-expc rtol=1e-13 atol=1e-14";
  } else {
    ref_primary = v8;
    primary_name = "arkode-v8-expc rtol=1e-13 atol=1e-14";
    ref_secondary = integrate_once(P.sys, P.x0, P.tf, "rkmk4", fine, scratch, false);
    secondary_name = "rkmk4 dt=" + format_number(dt_fine);
  }
  const double ref_accuracy = state_error(ref_primary, ref_secondary);

  std::vector<SchemeRun> runs;
  for (const auto& s : schemes) {
    const bool adaptive = scheme_info(s).adaptive;
    for (double h : adaptive ? tols : dts) runs.push_back({s, adaptive, h});
  }

  std::ostringstream fp;
  fp << "study=converge\nproblem=" << problem_name << "\nschemes=";
  for (const auto& s : schemes) fp << s << ",";
  fp << "\ndts=" << vm["dts"].as<std::string>() << "\ntols=" << vm["tols"].as<std::string>()
     << "\nrepeats=" << repeats << "\n" << to_ini(cfg);
  study::Evaluator ev("converge", cmd.require_out(), fp.str(), co.jobs, !cmd.quiet());

  // Row: scheme,kind,h,error,steps,rhs_evals,rejected,projections,chart_switches,orth_defect,
  //      energy_drift,status,wall_s
  const std::vector<std::string> rows = ev.run("runs", runs.size(), [&](std::size_t i) {
    const SchemeRun& r = runs[i];
    IntegratorOptions o = base;
    if (r.adaptive) {
      o.rtol = r.h;
      o.atol = r.h;
    } else {
      o.dt = r.h;
    }
    RunOut out;
    std::vector<double> walls;
    std::string status = "ok";
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      try {
        const auto x = integrate_once(P.sys, P.x0, P.tf, r.scheme, o, out, P.energy);
        out.error = state_error(x, ref_primary);
      } catch (const IntegratorFailure& e) {
        status = "failed";
        out.error = std::nan("");
        out.failure = e.what();
      }
      walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (status != "ok") break;
    }
    std::sort(walls.begin(), walls.end());
    out.wall_s = walls[walls.size() / 2];
    std::string row = r.scheme + "," + (r.adaptive ? "tol" : "dt") + "," + csv_number(r.h) + "," +
                      csv_number(out.error) + "," + std::to_string(out.stats.steps) + "," +
                      std::to_string(out.stats.rhs_evals) + "," + std::to_string(out.stats.rejected) +
                      "," + std::to_string(out.stats.projections) + "," +
                      std::to_string(out.stats.chart_switches) + "," + csv_number(out.orth_defect) +
                      "," + csv_number(out.energy_drift) + "," + status + "," + csv_number(out.wall_s);
    return row;
  });

  if (!study::is_root()) {
    ev.finish();
    return cli::exit_ok;
  }

  // Parse rows back (one source of truth for resumed and fresh rows).
  struct Parsed {
    std::string scheme, kind, status;
    double h, error, orth, drift, wall;
    std::size_t rhs;
    std::string csv_no_wall;
  };
  std::vector<Parsed> parsed;
  for (const auto& row : rows) {
    std::vector<std::string> f;
    std::stringstream ss(row);
    std::string item;
    while (std::getline(ss, item, ',')) f.push_back(item);
    Parsed p;
    p.scheme = f[0];
    p.kind = f[1];
    p.h = std::stod(f[2]);
    p.error = std::stod(f[3]);
    p.rhs = static_cast<std::size_t>(std::stoull(f[5]));
    p.orth = std::stod(f[9]);
    p.drift = std::stod(f[10]);
    p.status = f[11];
    p.wall = std::stod(f[12]);
    p.csv_no_wall = row.substr(0, row.rfind(','));
    parsed.push_back(p);
  }

  OutputDir dir(cmd.require_out());
  std::string conv =
      "scheme,kind,h,error,steps,rhs_evals,rejected,projections,chart_switches,orth_defect,energy_drift,status\n";
  std::string wp = "scheme,kind,h,error,rhs_evals,wall_s_median\n";
  for (const auto& p : parsed) {
    conv += p.csv_no_wall + "\n";
    wp += p.scheme + "," + p.kind + "," + csv_number(p.h) + "," + csv_number(p.error) + "," +
          std::to_string(p.rhs) + "," + csv_number(p.wall) + "\n";
  }
  write_file_atomic(dir.path() / "convergence.csv", conv);
  write_file_atomic(dir.path() / "work_precision.csv", wp);

  // Orders and costs.
  const double floor = std::max(100.0 * ref_accuracy, 1e-13);
  JsonWriter oj;
  oj.begin_object();
  std::string cost = "scheme,target_error,rhs_evals,wall_s\n";
  for (const auto& s : schemes) {
    std::vector<std::pair<double, double>> pts, ec_rhs, ec_wall;
    bool adaptive = false;
    for (const auto& p : parsed)
      if (p.scheme == s) {
        adaptive = p.kind == "tol";
        pts.emplace_back(p.h, p.error);
        if (std::isfinite(p.error)) {
          ec_rhs.emplace_back(p.error, static_cast<double>(p.rhs));
          ec_wall.emplace_back(p.error, p.wall);
        }
      }
    const OrderEstimate est = estimate_order(pts, floor);
    oj.key(s).begin_object();
    oj.key("kind").value(adaptive ? "tol" : "dt");
    oj.key("nominal_order").value(scheme_info(s).order);
    if (est.fit) {
      oj.key("order").value(est.fit->slope);
      oj.key("range").begin_array(true).value(est.h_min).value(est.h_max).end_array();
      oj.key("residual").value(est.fit->residual);
      oj.key("points").value(est.fit->n);
      oj.key("error_constant").value(std::exp(est.fit->intercept));
      // Fixed-step schemes: order more than 0.2 below the nominal one = the scheme is not what it
      // claims (or the range is not asymptotic: see residual and range).
      if (!adaptive) oj.key("deficient").value(est.fit->slope < scheme_info(s).order - 0.2);
    } else {
      oj.key("order").null().key("range").null().key("residual").null();
      oj.key("note").value(est.note);
    }
    oj.end_object();
    for (double target : {1e-4, 1e-6, 1e-8}) {
      const auto c = cost_at(ec_rhs, target), w = cost_at(ec_wall, target);
      cost += s + "," + csv_number(target) + "," + (c ? csv_number(*c) : "") + "," +
              (w ? csv_number(*w) : "") + "\n";
    }
  }
  oj.end_object();
  write_file_atomic(dir.path() / "orders.json", oj.str());
  write_file_atomic(dir.path() / "cost_to_reach.csv", cost);
  {
    JsonWriter j;
    j.begin_object().key("problem").value(problem_name).key("tf").value(P.tf);
    j.key("primary").value(primary_name).key("secondary").value(secondary_name);
    j.key("reference_difference").value(ref_accuracy);
    j.key("error_floor").value(floor);
    j.key("note").value("orders are fitted to errors above the floor = max(100 x reference difference, 1e-13)");
    j.end_object();
    write_file_atomic(dir.path() / "reference.json", j.str());
  }
  write_file_atomic(dir.path() / "config.ini", to_ini(cfg));
  {
    JsonWriter j;
    j.begin_object().key("tool").value("varp").key("version").value(VARP_VERSION);
    j.key("study").value("converge").key("problem").value(problem_name);
    j.key("command").value(cli::shell_join(cli::invocation())).key("utc").value(utc_timestamp());
    j.key("seed").value(co.seed).key("jobs").value(study::resolve_jobs(co.jobs));
    j.key("mpi_ranks").value(study::mpi_size());
    j.key("evaluated").value(ev.evaluated()).key("resumed").value(ev.resumed());
    j.key("note").value("wall_s_median in work_precision.csv is a measurement (it varies run to run and with --jobs); every other column is reproducible");
    j.end_object();
    write_file_atomic(dir.path() / "manifest.json", j.str());
  }
  dir.commit();
  ev.finish();
  if (!cmd.quiet()) {
    std::cout << "converge (" << problem_name << "): reference difference " << format_number(ref_accuracy)
              << "; wrote " << dir.final_path().string() << "\n";
  }
  return cli::exit_ok;
}

}  // namespace

int run_converge(const std::vector<std::string>& args) {
  return cli::guarded("converge", [&]() -> int {
    cli::RunCommand cmd(
        "converge", "--out DIR [options]",
        "Convergence study: for each scheme, the error at sim.tf against a reference over a step "
        "sequence\n(fixed-step schemes) or a tolerance sequence (adaptive and SUNDIALS schemes); "
        "orders (least-squares\nslope over the asymptotic range), invariants, work-precision and "
        "the cost to reach errors 1e-4,\n1e-6, 1e-8. Writes convergence.csv, orders.json, "
        "work_precision.csv, cost_to_reach.csv,\nreference.json, config.ini, manifest.json.");
    cmd.own_options().add_options()
        ("problem", cli::po::value<std::string>()->default_value("flight"),
         "flight | rigid-body | so3-varp (see the file header)")
        ("schemes", cli::po::value<std::string>(), "comma-separated schemes (default: all but the negative control rkmk4-bad-weights)")
        ("dts", cli::po::value<std::string>()->default_value("0.04,0.02,0.01,0.005,0.0025,0.00125"),
         "steps of the fixed-step schemes (s)")
        ("tols", cli::po::value<std::string>()->default_value("1e-4,1e-5,1e-6,1e-7,1e-8,1e-9,1e-10"),
         "tolerances (rtol = atol) of the adaptive schemes")
        ("repeats", cli::po::value<int>()->default_value(3), "timed repetitions per run (median)");
    study::add_common_options(cmd.own_options());
    if (!cmd.parse(args)) return cli::exit_ok;
    const study::CommonStudyOptions co = study::read_common_options(cmd.vm());
    Config& cfg = cmd.config();
    validate(cfg);
    cmd.require_out();
    const std::string problem = cmd.vm()["problem"].as<std::string>();
    if (problem == "flight") {
      Problem<DoubleVarpLoop> P{make_loop(cfg), initial_state(cfg), cfg.sim.tf, false, std::nullopt};
      return run_problem(cmd, problem, P, co);
    }
    if (problem == "rigid-body") {
      if (cfg.vehicle.Jx != cfg.vehicle.Jy)
        throw ConfigError("--problem rigid-body: the closed form needs vehicle.Jx == vehicle.Jy");
      Problem<RigidBody> P;
      P.sys.J = cfg.vehicle.inertia();
      P.x0.R = so3::Exp(cfg.init.rotvec);
      P.x0.x = cfg.init.omega;
      P.tf = cfg.sim.tf;
      P.exact = rigid_body_axisymmetric(P.sys.J, P.x0, P.tf);
      return run_problem(cmd, problem, P, co);
    }
    if (problem == "so3-varp") {
      Problem<So3VarpLoop> P;
      P.sys.params.mu = cfg.gains.mu;
      P.sys.params.alpha = 0.0;
      VarpAttitude attract;
      attract.Ca = cfg.gains.C1;
      attract.la = 1.0;
      VarpAttitude repel;
      repel.R = so3::Exp(Vec3(so3::kPi / 2.0, 0.0, 0.0));
      repel.Cr = 0.5;
      repel.lr = 0.5;
      P.sys.params.attitudes = {attract, repel};
      P.x0.R = so3::Exp(cfg.init.rotvec);
      P.x0.x = cfg.init.omega;
      P.tf = cfg.sim.tf;
      P.energy = true;
      return run_problem(cmd, problem, P, co);
    }
    throw ConfigError("--problem: unknown problem '" + problem + "' (valid: flight, rigid-body, so3-varp)");
  });
}

}  // namespace varp
