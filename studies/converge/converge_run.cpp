// run_converge (converge.hpp): the problems, their references and the timed runs of each scheme.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <utility>

#include "varp/integrators/registry.hpp"
#include "varp/loops/rigid_body.hpp"
#include "varp/loops/so3_varp_loop.hpp"
#include "varp/sim/flight.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/converge/converge.hpp"

namespace varp::studies {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// What one integration of a problem measured. Filled as the integration goes: when a scheme
/// fails, orth_defect covers the states up to the failure and x and stats are left as they were.
struct Outcome {
  DynamicState x;
  IntegratorStats stats;
  double orth_defect = 0.0;  // max ||R^T R - I||_F over the accepted states
  double energy_drift = kNaN;
};

/// A problem as the study sees it: an integration from its initial state over [0, tf].
struct Problem {
  double tf = 0.0;
  int dim = 0;                  // n of SO(3) x R^n
  bool energy = false;          // the runs report the Lyapunov energy drift
  bool at_equilibrium = false;  // starts at an equilibrium that nothing disturbs
  std::optional<DynamicState> exact;  // the closed form at tf, if known
  /// Throws IntegratorFailure when the scheme cannot continue.
  std::function<void(const std::string& scheme, const IntegratorOptions& o, bool energy, Outcome& out)> integrate;
};

/// |a - b| summed in the order Eigen sums a fixed-size vector of that size (dynamic-size vectors
/// are summed in another order): the errors are those of the loops' own LieState<N>, to the last bit.
template <int... N>
double difference_norm(const Eigen::VectorXd& a, const Eigen::VectorXd& b, std::integer_sequence<int, N...>) {
  double r = 0.0;
  const bool fixed = ((a.size() == N && (r = (Eigen::Map<const Eigen::Matrix<double, N, 1>>(a.data()) -
                                              Eigen::Map<const Eigen::Matrix<double, N, 1>>(b.data()))
                                                 .norm(),
                                         true)) ||
                      ...);
  return fixed ? r : (a - b).norm();
}

double state_error(const DynamicState& a, const DynamicState& b) {
  return so3::Log(a.R.transpose() * b.R).norm() + difference_norm(a.x, b.x, std::make_integer_sequence<int, 33>{});
}

/// One integration of a copy of sys0 from x0 over [0, tf], tracking the invariants.
template <class Sys>
void integrate_typed(const Sys& sys0, const typename Sys::state_type& x0, double tf, const std::string& scheme,
                     const IntegratorOptions& o, bool energy, Outcome& out) {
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
        else dissip += 0.5 * (r + rate_prev) * (t - t_prev);  // trapezoidal rule over the step
        rate_prev = r;
      }
    }
    t_prev = t;
    first = false;
    return true;
  };
  out.stats = run_scheme(scheme, sys, x, 0.0, tf, o, obs);
  if constexpr (requires { sys.energy(x); sys.energy_rate(x); }) {
    if (energy) out.energy_drift = sys.energy(x) - E0 - dissip;
  }
  out.x = {x.R, x.x};
}

/// A test system of the integrators (not a law's loop): integrated through the scheme registry.
template <class Sys>
Problem typed_problem(const Sys& sys, const typename Sys::state_type& x0, double tf, bool energy) {
  Problem P;
  P.tf = tf;
  P.dim = static_cast<int>(x0.x.size());
  P.energy = energy;
  typename Sys::deriv_type d;
  sys(x0, 0.0, d);
  P.at_equilibrium = d.xi.isZero(0.0) && d.x.isZero(0.0);
  P.integrate = [sys, x0, tf](const std::string& scheme, const IntegratorOptions& o, bool e, Outcome& out) {
    integrate_typed(sys, x0, tf, scheme, o, e, out);
  };
  return P;
}

bool observe_orthogonality(void* user, double /*t*/, const Mat3& R, const double* /*x*/, int /*n*/) {
  double& defect = *static_cast<double*>(user);
  defect = std::max(defect, so3::orthogonality_defect(R));
  return true;
}

/// The configured closed loop (make_system): its field, events and targets decide the equilibrium.
Problem flight_problem(const Config& cfg) {
  // The levels of --dts reach steps above 1 / rate, which a sampled controller would cut at its
  // samples (the step measured would not be the one taken): the problem is the continuous law's.
  if (cfg.controller.rate > 0.0)
    throw ConfigError("--controller.rate: --problem flight measures the schemes on the continuous closed loop "
                      "(a sampled controller cuts every step longer than 1 / rate at its samples, so the steps "
                      "of --dts would not be those taken), got " +
                      format_number(cfg.controller.rate) + " Hz; leave out --controller.rate");
  const std::shared_ptr<const System> sys = make_system(cfg);
  const DynamicState x0 = sys->initial_state();
  Problem P;
  P.tf = cfg.sim.tf;
  P.dim = sys->dim();
  Vec3 xi;
  Eigen::VectorXd xdot;
  sys->field(x0, 0.0, xi, xdot);
  P.at_equilibrium = xi.isZero(0.0) && xdot.isZero(0.0) && !std::isfinite(sys->next_event(0.0)) &&
                     flight_environment(cfg).targets.size() <= 1;
  const double tf = P.tf;
  P.integrate = [sys, x0, tf](const std::string& scheme, const IntegratorOptions& o, bool, Outcome& out) {
    DynamicState x = x0;
    out.orth_defect = 0.0;
    out.stats = sys->integrate(scheme, o, x, 0.0, tf, &observe_orthogonality, &out.orth_defect);
    out.x = std::move(x);
  };
  return P;
}

Problem rigid_body_problem(const Config& cfg) {
  if (cfg.vehicle.Jx != cfg.vehicle.Jy)
    throw ConfigError("--problem rigid-body: the closed form needs vehicle.Jx == vehicle.Jy");
  RigidBody body;
  body.J = cfg.vehicle.inertia();
  LieState<3> x0;
  x0.R = so3::Exp(cfg.init.rotvec);
  x0.x = cfg.init.omega;
  Problem P = typed_problem(body, x0, cfg.sim.tf, false);
  const LieState<3> e = rigid_body_axisymmetric(body.J, x0, cfg.sim.tf);
  P.exact = DynamicState{e.R, e.x};
  return P;
}

Problem so3_varp_problem(const Config& cfg) {
  So3VarpLoop loop;
  loop.params.mu = cfg.gains.mu;
  loop.params.alpha = 0.0;
  VarpAttitude attract;
  attract.Ca = cfg.gains.C1;
  attract.la = 1.0;
  VarpAttitude repel;
  repel.R = so3::Exp(Vec3(so3::kPi / 2.0, 0.0, 0.0));
  repel.Cr = 0.5;
  repel.lr = 0.5;
  loop.params.attitudes = {attract, repel};
  LieState<3> x0;
  x0.R = so3::Exp(cfg.init.rotvec);
  x0.x = cfg.init.omega;
  return typed_problem(loop, x0, cfg.sim.tf, true);
}

struct ProblemRow {
  std::string name;
  Problem (*make)(const Config&);
  std::string hint;  // the options that move the problem off its equilibrium
};

const std::vector<ProblemRow>& problem_table() {
  static const std::vector<ProblemRow> t{
      {"flight", flight_problem,
       "pass --scenario NAME ('varp scenarios' lists them), a --config file, or move the start or the target "
       "(--init.q, --target.q)"},
      {"rigid-body", rigid_body_problem, "give the body an angular velocity (--init.omega=WX,WY,WZ)"},
      {"so3-varp", so3_varp_problem, "start away from the attractive attitude (--init.rotvec, --init.omega)"}};
  return t;
}

void check_lists(const ConvergeOptions& o, double tf) {
  if (o.schemes.empty()) throw ConfigError("--schemes: empty list");
  for (const auto& s : o.schemes)
    if (std::find(scheme_names().begin(), scheme_names().end(), s) == scheme_names().end())
      throw ConfigError("--schemes: unknown scheme '" + s + "' (valid: " + scheme_list_text() + ")");
  for (const auto& [option, list] : {std::pair{"--dts", &o.dts}, std::pair{"--tols", &o.tols}}) {
    if (list->empty()) throw ConfigError(std::string(option) + ": empty list");
    for (const double h : *list)
      if (!(h > 0.0) || !std::isfinite(h))
        throw ConfigError(std::string(option) + ": expected positive numbers, got " + format_number(h));
  }
  if (o.repeats < 1) throw ConfigError("--repeats: must be at least 1");
  for (const double dt : o.dts)
    if (dt > tf)
      throw ConfigError("--dts: step " + format_number(dt) + " exceeds the final time " + format_number(tf));
}

/// The problem of o, refused as check_converge says.
Problem checked_problem(const ConvergeOptions& o, const Config& cfg) {
  const auto& table = problem_table();
  const auto row = std::find_if(table.begin(), table.end(), [&](const ProblemRow& r) { return r.name == o.problem; });
  if (row == table.end())
    throw ConfigError("--problem: unknown problem '" + o.problem + "' (valid: " + text::join(converge_problems(), ", ") +
                      ")");
  Problem P = row->make(cfg);
  if (P.at_equilibrium)
    throw ConfigError("--problem " + o.problem +
                      ": the initial state is an equilibrium (the vector field is 0 at t = 0 and nothing "
                      "changes it later), so every scheme is exact and no order can be measured; " +
                      row->hint);
  check_lists(o, P.tf);
  return P;
}

IntegratorOptions base_options(const Config& cfg) {
  IntegratorOptions o;
  o.dt = cfg.sim.dt;
  o.rtol = cfg.sim.rtol;
  o.atol = cfg.sim.atol;
  o.dt_max = cfg.sim.dt_max;
  o.dt_min = cfg.sim.dt_min;
  o.psi_max = cfg.sim.psi_max;
  return o;
}

/// The two references: the closed form and arkode-v8-expc at rtol 1e-13 when a closed form is
/// known, else arkode-v8-expc and rkmk4 at a quarter of the finest step (independent methods:
/// their difference estimates the reference's accuracy).
ConvergeReference reference_of(const Problem& P, const IntegratorOptions& base, double dt_fine) {
  IntegratorOptions tight = base;
  tight.rtol = 1e-13;
  tight.atol = 1e-14;
  tight.dt = 1e-3;
  Outcome v8;
  P.integrate("arkode-v8-expc", tight, false, v8);
  ConvergeReference ref;
  const std::string v8_name = "arkode-v8-expc rtol=1e-13 atol=1e-14";
  if (P.exact) {
    ref.primary_state = *P.exact;
    ref.primary = "closed form (torque-free axisymmetric body)";
    ref.secondary_state = v8.x;
    ref.secondary = v8_name;
  } else {
    IntegratorOptions fine = base;
    fine.dt = dt_fine;
    Outcome rk;
    P.integrate("rkmk4", fine, false, rk);
    ref.primary_state = v8.x;
    ref.primary = v8_name;
    ref.secondary_state = rk.x;
    ref.secondary = "rkmk4 dt=" + format_number(dt_fine);
  }
  ref.difference = state_error(ref.primary_state, ref.secondary_state);
  ref.floor = converge_error_floor(ref.difference);
  return ref;
}

struct RunSpec {
  std::string scheme;
  bool adaptive = false;
  double h = 0.0;
};

std::vector<RunSpec> run_specs(const ConvergeOptions& o) {
  std::vector<RunSpec> specs;
  for (const auto& s : o.schemes) {
    const bool adaptive = scheme_info(s).adaptive;
    for (const double h : adaptive ? o.tols : o.dts) specs.push_back({s, adaptive, h});
  }
  return specs;
}

/// The run `spec`, repeated for its median wall time (a failed repeat ends the repeats).
ConvergeRun measure(const Problem& P, const RunSpec& spec, const IntegratorOptions& base, const DynamicState& ref,
                    int repeats) {
  IntegratorOptions o = base;
  if (spec.adaptive) {
    o.rtol = spec.h;
    o.atol = spec.h;
  } else {
    o.dt = spec.h;
  }
  ConvergeRun r;
  r.scheme = spec.scheme;
  r.adaptive = spec.adaptive;
  r.h = spec.h;
  Outcome out;
  std::vector<double> walls;
  for (int k = 0; k < repeats && !r.failed; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      P.integrate(spec.scheme, o, P.energy, out);
      r.error = state_error(out.x, ref);
    } catch (const IntegratorFailure&) {
      r.failed = true;
      r.error = kNaN;
    }
    walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(walls.begin(), walls.end());
  r.wall_s = walls[walls.size() / 2];
  r.steps = out.stats.steps;
  r.rhs_evals = out.stats.rhs_evals;
  r.rejected = out.stats.rejected;
  r.projections = out.stats.projections;
  r.chart_switches = out.stats.chart_switches;
  r.orth_defect = out.orth_defect;
  r.energy_drift = out.energy_drift;
  return r;
}

}  // namespace

const std::vector<std::string>& converge_problems() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& r : problem_table()) v.push_back(r.name);
    return v;
  }();
  return names;
}

std::vector<std::string> converge_default_schemes() { return default_study_schemes(); }

void check_converge(const ConvergeOptions& o, const Config& cfg) { (void)checked_problem(o, cfg); }

std::string converge_fingerprint(const ConvergeOptions& o, const Config& cfg) {
  std::vector<std::string> dts, tols;
  for (const double h : o.dts) dts.push_back(format_number(h));
  for (const double h : o.tols) tols.push_back(format_number(h));
  return "study=converge\nproblem=" + o.problem + "\nschemes=" + text::join(o.schemes, ",") +
         "\ndts=" + text::join(dts, ",") + "\ntols=" + text::join(tols, ",") +
         "\nrepeats=" + std::to_string(o.repeats) + "\n" + to_ini(cfg);
}

ConvergeResult run_converge(const ConvergeOptions& o, const Config& cfg, engine::Context& ctx) {
  const Problem P = checked_problem(o, cfg);
  ConvergeResult r;
  r.options = o;
  r.config = cfg;
  r.tf = P.tf;
  r.state_dim = P.dim;
  const IntegratorOptions base = base_options(cfg);
  r.reference = reference_of(P, base, *std::min_element(o.dts.begin(), o.dts.end()) / 4.0);
  const std::vector<RunSpec> specs = run_specs(o);
  ctx.begin("converge", converge_fingerprint(o, cfg));
  r.runs = ctx.map<ConvergeRun>("runs", specs.size(), [&](std::size_t i) {
    return measure(P, specs[i], base, r.reference.primary_state, o.repeats);
  });
  r.orders = scheme_orders(r.runs, o.schemes, r.reference.floor);
  r.threads = ctx.threads();
  r.ranks = ctx.ranks();
  r.evaluated = ctx.evaluated();
  r.resumed = ctx.resumed();
  return r;
}

}  // namespace varp::studies
