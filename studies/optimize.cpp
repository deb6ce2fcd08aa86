// `varp optimize`: NLopt searches controller parameters (by default the VARP gains) for the
// shortest time to target and the least control effort over a scenario set, under the rotor-speed
// limits, as a reproducible computation (README "Optimisation").
//
// Problem. Decision variables x_j (--params: any numeric parameters, with bounds), searched in
// the unit cube u in [0, 1]^n: x = exp(log lo + u (log hi - log lo)) where lo > 0 (a positive
// scale), x = lo + u (hi - lo) otherwise (or with --linear). The scenario set (--scenarios, catalog
// entries, plus --random N random-initial-condition flights of --random-scenario with
// sim.seed = derive_seed(--seed, i)) is the same at every evaluation: common random numbers.
// Per flight i:
//   T_i = time_to_target                          settled on the final target (met_target)
//       = sim.tf + k_miss final_distance          status ok but not settled by sim.tf
//       = 2 sim.tf + k_miss final_distance        stopped early (diverged, upside down, failure)
//     (k_miss = 10 s/m: a finite penalty, ordered by how close the flight got), or with
//     --time-measure itae T_i = int t |q_t - q| dt, a stopped flight's last distance held to sim.tf;
//   E_i = integrated_effort (eq. 50 integrated, rad/s);  J_i = w_t T_i + w_e E_i.
// Objective J = mean_i J_i (--aggregate mean) or max_i J_i (worst). Constraints (NLopt vector
// inequality constraint, c <= 0 feasible; flight_limits.hpp):
//   c_band    = max_i band_violation_i        (rad/s) every allocated rotor speed in [w_min, w_max]
//   c_w2      = -min_i min_w2_i / w_min^2     (1)     realizable allocation w^2 >= 0
//   c_r33     = -min_i min_r33_i              (1)     R33 > 0
//   c_stopped = number of flights not ok      (1)     no flight diverged or failed
//   c_tilt    = max_i max_tilt_deg_i - --max-tilt (deg), if given
//   c_effort  = E_agg - epsilon                        (Pareto levels only)
// A constraint value of +inf or NaN is passed to NLopt as 1e6, -inf (nothing to measure: a flight
// that stopped at t = 0, counted by c_stopped) as -1e6.
//
// Algorithms (--algorithm): GN_ISRES, LN_COBYLA, AUGLAG/<LN_SBPLX|LN_BOBYQA|GN_DIRECT_L|GN_CRS2_LM>
// and the default GN_ISRES+LN_COBYLA (global search with 60 % of the budget, then a local polish
// from the best point found). --budget counts distinct evaluations of the scenario set (NLopt asks
// for the objective and the constraints at one point: evaluated once). nlopt::srand(--seed) makes
// the stochastic algorithms repeat; --max-time makes a run time-dependent (documented).
//
// Outputs (--out DIR): history.csv (every evaluation), best.ini (the best feasible values, a config
// for varp simulate/reproduce --config), best_flights.csv (the set at the best point),
// validation.csv / validation.md (start and best on held-out random flights, seeds
// derive_seed(--seed, 1000000 + i)), pareto.csv (--pareto K), optimize.md, summary.json,
// config.ini, manifest.json. The evaluations of a set run on --jobs threads and MPI ranks; the
// results do not depend on either.
#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "catalog.hpp"
#include "cli.hpp"
#include "flight.hpp"
#include "output.hpp"
#include "params.hpp"
#include "simulate.hpp"
#include "studies.hpp"
#include "study.hpp"
#include "text.hpp"
#include "varp/random.hpp"

namespace varp {

namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;

constexpr double kMissPenalty = 10.0;          // k_miss (s/m): an unsettled flight's distance penalty
constexpr double kBadConstraint = 1e6;         // a non-finite constraint value, as NLopt sees it
constexpr std::uint64_t kValidationOffset = 1000000;  // held-out seeds: derive_seed(seed, offset + i)
constexpr std::size_t kMaxRandom = 100000;     // --random, --validate: at most this many flights

using text::join;
using text::split_list;
using text::trim;

std::string num(double x) { return format_number(x); }

std::string g4(double x) {
  if (!std::isfinite(x)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

double parse_number(const std::string& text, const std::string& what) {
  const std::string t(trim(text));
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || !end || *end != '\0' || !std::isfinite(v))
    throw ConfigError(what + ": expected a number, got '" + t + "'");
  return v;
}

// ---------------------------------------------------------------- decision variables

struct Variable {
  std::string name;
  const ParamSpec* spec = nullptr;
  double lo = 0.0, hi = 0.0, start = 0.0;
  bool log = false;  // searched in log space (lo > 0 and not --linear)

  double from_unit(double u) const {
    u = std::clamp(u, 0.0, 1.0);
    if (log) return std::exp(std::log(lo) + u * (std::log(hi) - std::log(lo)));
    return lo + u * (hi - lo);
  }
  double to_unit(double x) const {
    if (hi == lo) return 0.0;
    if (log) return (std::log(x) - std::log(lo)) / (std::log(hi) - std::log(lo));
    return (x - lo) / (hi - lo);
  }
};

/// Default bounds of the known gains (README "Optimisation"): wide, positive, a decade or more
/// around the defaults; other parameters default to [x0 / 10, 10 x0] for a positive start x0.
std::optional<std::pair<double, double>> default_bounds(const std::string& name, double x0) {
  static const std::map<std::string, std::pair<double, double>> table{
      {"gains.C1", {0.2, 40.0}},    {"gains.l1", {0.05, 20.0}}, {"gains.C2", {1e-3, 0.5}},
      {"gains.l2", {2.0, 2000.0}},  {"gains.Ceta", {0.01, 2.0}}, {"gains.mu", {0.05, 10.0}},
      {"gains.kv", {0.2, 20.0}},    {"gains.kappa", {0.05, 20.0}}};
  if (const auto it = table.find(name); it != table.end()) return it->second;
  if (x0 > 0.0) return std::make_pair(x0 / 10.0, x0 * 10.0);
  return std::nullopt;
}

std::vector<std::string> default_params(const std::string& law) {
  if (law == "geometric-se3") return {"gains.se3_kx", "gains.se3_kv", "gains.se3_kR", "gains.se3_kW"};
  std::vector<std::string> p{"gains.C1", "gains.l1", "gains.C2", "gains.l2", "gains.Ceta", "gains.mu"};
  if (law == "double-varp-damped") p.push_back("gains.kv");
  if (law == "so3-varp-full") p.push_back("gains.kappa");
  return p;
}

/// --params "a,b=lo:hi,...", with the start values of `base` and the --linear names.
std::vector<Variable> parse_variables(const std::string& text, const Config& base,
                                      const std::vector<std::string>& linear) {
  std::vector<Variable> vars;
  for (const auto& item : split_list(text, ',')) {
    Variable v;
    const std::size_t eq = item.find('=');
    v.name = std::string(trim(std::string_view(item).substr(0, eq)));
    v.spec = find_param(v.name);
    if (!v.spec) throw ConfigError("--params: unknown parameter '" + v.name + "'");
    if (v.spec->type != ParamType::number || !v.spec->number)
      throw ConfigError("--params: '" + v.name + "' is not a number parameter (" + v.spec->doc +
                        "); only numbers can be optimised");
    for (const auto& other : vars)
      if (other.name == v.name) throw ConfigError("--params: '" + v.name + "' is given twice");
    Config probe = base;
    v.start = *v.spec->number(probe);
    if (eq != std::string::npos) {
      const std::string range = item.substr(eq + 1);
      const std::size_t colon = range.find(':');
      if (colon == std::string::npos)
        throw ConfigError("--params: " + v.name + ": expected bounds LO:HI after '=', got '" + range + "'");
      v.lo = parse_number(range.substr(0, colon), "--params: " + v.name + " lower bound");
      v.hi = parse_number(range.substr(colon + 1), "--params: " + v.name + " upper bound");
    } else {
      const auto b = default_bounds(v.name, v.start);
      if (!b)
        throw ConfigError("--params: " + v.name + ": no default bounds for a start value of " + num(v.start) +
                          "; give them as " + v.name + "=LO:HI");
      v.lo = b->first;
      v.hi = b->second;
    }
    if (v.lo > v.hi)
      throw ConfigError("--params: " + v.name + ": the lower bound " + num(v.lo) + " exceeds the upper bound " +
                        num(v.hi));
    if (!(v.start >= v.lo && v.start <= v.hi))
      throw ConfigError("--params: " + v.name + ": the start value " + num(v.start) +
                        " (the base configuration's; set it with --" + v.name + "=...) is outside the bounds [" +
                        num(v.lo) + ", " + num(v.hi) + "]");
    v.log = v.lo > 0.0 && std::find(linear.begin(), linear.end(), v.name) == linear.end();
    vars.push_back(v);
  }
  for (const auto& l : linear)
    if (std::none_of(vars.begin(), vars.end(), [&](const Variable& v) { return v.name == l; }))
      throw ConfigError("--linear: '" + l + "' is not one of --params");
  if (vars.empty()) throw ConfigError("--params: no parameter given");
  return vars;
}

// ---------------------------------------------------------------- algorithms

struct AlgorithmSpec {
  std::string name;
  std::string about;
};

const std::vector<AlgorithmSpec>& algorithms() {
  static const std::vector<AlgorithmSpec> a{
      {"GN_ISRES+LN_COBYLA", "global ISRES with 60 % of the budget, then a COBYLA polish from the best point (default)"},
      {"GN_ISRES", "improved stochastic ranking evolution strategy (global, constraints by ranking)"},
      {"LN_COBYLA", "constrained optimisation by linear approximations (local, derivative-free)"},
      {"AUGLAG/LN_SBPLX", "augmented Lagrangian, Subplex subproblems (local)"},
      {"AUGLAG/LN_BOBYQA", "augmented Lagrangian, BOBYQA subproblems (local)"},
      {"AUGLAG/GN_DIRECT_L", "augmented Lagrangian, DIRECT-L subproblems (global)"},
      {"AUGLAG/GN_CRS2_LM", "augmented Lagrangian, controlled random search subproblems (global)"},
  };
  return a;
}

std::string algorithm_list() {
  std::vector<std::string> n;
  for (const auto& a : algorithms()) n.push_back(a.name);
  return join(n);
}

// ---------------------------------------------------------------- the scenario set

struct Flight {
  std::string name;      // scenario, or "<scenario>/rand<i>"
  std::string scenario;  // the catalog entry it starts from
  Config cfg;            // with the start values (the decision variables are set per evaluation)
};

struct ObjectiveSpec {
  double w_t = 1.0;    // (1/s) per second of time measure (settling) or per m s^2 (itae)
  double w_e = 10.0;   // (s/rad) per rad/s of integrated effort
  bool worst = false;  // aggregate: max instead of mean
  bool itae = false;   // time measure: itae instead of the settling time
  std::optional<double> max_tilt;  // (deg)
};

/// One flight's contribution.
struct FlightResult {
  std::string status;
  bool met = false;
  double time = 0.0;     // T_i
  double effort = 0.0;   // E_i (rad/s)
  double band = 0.0, min_w2 = 0.0, min_r33 = 0.0, max_tilt = 0.0;
  std::optional<double> time_to_target;

  static FlightResult of(const Summary& s, const Config& c, const ObjectiveSpec& o) {
    FlightResult r;
    r.status = to_string(s.status);
    r.met = s.met_target();
    r.time_to_target = s.time_to_target;
    const bool ok = s.status == FlightStatus::ok;
    const double tf = c.sim.tf;
    if (o.itae) {
      r.time = s.itae + (ok ? 0.0 : s.final_distance * 0.5 * (tf * tf - s.t_end * s.t_end));
    } else if (r.met) {
      r.time = *s.time_to_target;
    } else {
      r.time = (ok ? tf : 2.0 * tf) + kMissPenalty * s.final_distance;
    }
    r.effort = s.integrated_effort;
    r.band = s.limits.band_violation;
    r.min_w2 = s.limits.min_w2;
    r.min_r33 = s.limits.min_r33;
    r.max_tilt = s.max_tilt_deg;
    return r;
  }
  double objective(const ObjectiveSpec& o) const { return o.w_t * time + o.w_e * effort; }

  // A text row (exact numbers) for parallel_map, and back.
  std::string encode() const {
    return status + ' ' + (met ? "1 " : "0 ") + num(time) + ' ' + num(effort) + ' ' + num(band) + ' ' +
           num(min_w2) + ' ' + num(min_r33) + ' ' + num(max_tilt) + ' ' +
           (time_to_target ? num(*time_to_target) : std::string("-"));
  }
  static FlightResult decode(const std::string& text) {
    std::istringstream is(text);
    FlightResult r;
    std::string met, f[7];
    is >> r.status >> met >> f[0] >> f[1] >> f[2] >> f[3] >> f[4] >> f[5] >> f[6];
    const auto d = [](const std::string& x) { return std::strtod(x.c_str(), nullptr); };
    r.met = met == "1";
    r.time = d(f[0]);
    r.effort = d(f[1]);
    r.band = d(f[2]);
    r.min_w2 = d(f[3]);
    r.min_r33 = d(f[4]);
    r.max_tilt = d(f[5]);
    if (f[6] != "-") r.time_to_target = d(f[6]);
    return r;
  }
};

/// A constraint value as NLopt sees it: finite, NaN (an undefined margin) as a violation. A margin
/// of -inf (no instant to measure, e.g. a flight that stopped at t = 0; that flight is counted by
/// c_stopped) is satisfied.
double nlopt_value(double v) {
  if (std::isfinite(v)) return v;
  return v == -std::numeric_limits<double>::infinity() ? -kBadConstraint : kBadConstraint;
}

/// One evaluation of the set at one point.
struct Evaluation {
  std::vector<double> x;  // physical values of the variables
  std::vector<FlightResult> flights;
  double objective = 0.0, time_term = 0.0, effort_term = 0.0;  // J and its two terms
  double time_agg = 0.0, effort_agg = 0.0;                     // aggregated T and E (raw)
  std::size_t settled = 0;
  std::vector<double> c;  // constraints (c <= 0 feasible), in constraint_names() order
  bool feasible() const {
    return std::all_of(c.begin(), c.end(), [](double v) { return v <= 0.0; });
  }
  double violation() const {
    double m = 0.0;
    for (const double v : c) m = std::max(m, nlopt_value(v));
    return m;
  }
};

std::vector<std::string> constraint_names(const ObjectiveSpec& o, bool pareto) {
  std::vector<std::string> n{"c_band", "c_w2", "c_r33", "c_stopped"};
  if (o.max_tilt) n.push_back("c_tilt");
  if (pareto) n.push_back("c_effort");
  return n;
}

Evaluation aggregate(std::vector<double> x, std::vector<FlightResult> flights, const ObjectiveSpec& o,
                     double w_min, std::optional<double> effort_bound) {
  Evaluation e;
  e.x = std::move(x);
  e.flights = std::move(flights);
  const double n = static_cast<double>(e.flights.size());
  double band = -std::numeric_limits<double>::infinity(), min_w2 = std::numeric_limits<double>::infinity();
  double min_r33 = std::numeric_limits<double>::infinity(), tilt = 0.0, stopped = 0.0;
  std::size_t worst = 0;
  for (std::size_t i = 0; i < e.flights.size(); ++i) {
    const FlightResult& f = e.flights[i];
    if (f.objective(o) > e.flights[worst].objective(o)) worst = i;
    e.settled += f.met;
    band = std::max(band, f.band);
    min_w2 = std::min(min_w2, f.min_w2);
    min_r33 = std::min(min_r33, f.min_r33);
    tilt = std::max(tilt, f.max_tilt);
    stopped += f.status != "ok";
  }
  if (o.worst && !e.flights.empty()) {
    const FlightResult& f = e.flights[worst];
    e.time_agg = f.time;
    e.effort_agg = f.effort;
  } else {
    for (const auto& f : e.flights) {
      e.time_agg += f.time / n;
      e.effort_agg += f.effort / n;
    }
  }
  e.time_term = o.w_t * e.time_agg;
  e.effort_term = o.w_e * e.effort_agg;
  e.objective = e.time_term + e.effort_term;
  e.c = {band, -min_w2 / (w_min * w_min), -min_r33, stopped};
  if (o.max_tilt) e.c.push_back(tilt - *o.max_tilt);
  if (effort_bound) e.c.push_back(e.effort_agg - *effort_bound);
  return e;
}

/// Evaluates the set at points, in parallel, counting evaluations; every evaluation is kept.
class SetEvaluator {
 public:
  SetEvaluator(std::vector<Flight> flights, std::vector<Variable> vars, ObjectiveSpec o, int jobs, double w_min)
      : flights_(std::move(flights)), vars_(std::move(vars)), o_(o), jobs_(jobs), w_min_(w_min) {}

  /// The flights of `flights` at physical point x.
  std::vector<FlightResult> fly(const std::vector<Flight>& flights, const std::vector<double>& x) const {
    const std::vector<std::string> rows = study::parallel_map(flights.size(), jobs_, [&](std::size_t i) {
      Config c = flights[i].cfg;
      for (std::size_t j = 0; j < vars_.size(); ++j) *vars_[j].spec->number(c) = x[j];
      return FlightResult::of(run_flight(c), c, o_).encode();
    });
    std::vector<FlightResult> out;
    for (const auto& r : rows) out.push_back(FlightResult::decode(r));
    return out;
  }

  Evaluation evaluate(const std::vector<double>& x, std::optional<double> effort_bound) {
    const auto t0 = std::chrono::steady_clock::now();
    Evaluation e = aggregate(x, fly(flights_, x), o_, w_min_, effort_bound);
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++count_;
    return e;
  }

  const std::vector<Variable>& vars() const { return vars_; }
  const std::vector<Flight>& flights() const { return flights_; }
  const ObjectiveSpec& spec() const { return o_; }
  double w_min() const { return w_min_; }
  std::size_t count() const { return count_; }
  double seconds() const { return seconds_; }

 private:
  std::vector<Flight> flights_;
  std::vector<Variable> vars_;
  ObjectiveSpec o_;
  int jobs_;
  double w_min_;
  std::size_t count_ = 0;
  double seconds_ = 0.0;
};

// ---------------------------------------------------------------- the optimisation runs

struct HistoryRow {
  std::size_t index;
  std::string phase;
  Evaluation e;
};

/// One NLopt run on the unit cube, recording every distinct evaluation in `history`.
class Phase {
 public:
  /// cache: unit point -> history index, shared by the phases of one problem (the search and its
  /// polish; each Pareto level has its own, its constraints differ).
  using Cache = std::map<std::vector<double>, std::size_t>;
  Phase(SetEvaluator& ev, std::vector<HistoryRow>& history, Cache& cache, std::string name, std::size_t budget,
        std::optional<double> effort_bound, bool time_only, bool progress)
      : ev_(ev), history_(history), cache_(cache), name_(std::move(name)), budget_(budget),
        effort_bound_(effort_bound), time_only_(time_only), progress_(progress) {}

  /// Run `algorithm` (an entry of algorithms() other than the default pair) from unit point u0.
  /// Returns NLopt's result code as text.
  std::string run(const std::string& algorithm, std::vector<double> u0, double max_time, std::size_t population) {
    const unsigned n = static_cast<unsigned>(u0.size());
    const auto make = [&](const std::string& a) -> nlopt::opt {
      static const std::map<std::string, nlopt::algorithm> m{
          {"GN_ISRES", nlopt::GN_ISRES},       {"LN_COBYLA", nlopt::LN_COBYLA},
          {"LN_SBPLX", nlopt::LN_SBPLX},       {"LN_BOBYQA", nlopt::LN_BOBYQA},
          {"GN_DIRECT_L", nlopt::GN_DIRECT_L}, {"GN_CRS2_LM", nlopt::GN_CRS2_LM},
          {"AUGLAG", nlopt::AUGLAG}};
      return nlopt::opt(m.at(a), n);
    };
    const std::size_t slash = algorithm.find('/');
    nlopt::opt opt = make(slash == std::string::npos ? algorithm : algorithm.substr(0, slash));
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_min_objective(&Phase::objective_cb, this);
    const std::size_t m = constraint_count();
    opt.add_inequality_mconstraint(&Phase::constraint_cb, this, std::vector<double>(m, 0.0));
    opt.set_maxeval(static_cast<int>(budget_));
    if (max_time > 0.0) opt.set_maxtime(max_time);
    if (algorithm == "GN_ISRES" && population > 0) opt.set_population(static_cast<unsigned>(population));
    if (algorithm == "LN_COBYLA") {
      opt.set_initial_step(0.1);
      opt.set_xtol_abs(1e-4);
    }
    if (slash != std::string::npos) {
      nlopt::opt local = make(algorithm.substr(slash + 1));
      local.set_lower_bounds(std::vector<double>(n, 0.0));
      local.set_upper_bounds(std::vector<double>(n, 1.0));
      local.set_maxeval(static_cast<int>(std::max<std::size_t>(budget_ / 4, 2 * n + 2)));
      local.set_xtol_abs(1e-4);
      local.set_ftol_rel(1e-6);
      if (algorithm.substr(slash + 1) != "GN_DIRECT_L" && algorithm.substr(slash + 1) != "GN_CRS2_LM")
        local.set_initial_step(0.1);
      opt.set_local_optimizer(local);
      opt.set_xtol_abs(1e-4);
    }
    for (auto& u : u0) u = std::clamp(u, 0.0, 1.0);
    double f = 0.0;
    std::string result;
    try {
      result = result_text(opt.optimize(u0, f));
    } catch (const nlopt::forced_stop&) {
      result = stopped_for_budget_ ? "MAXEVAL_REACHED" : "FORCED_STOP";
    } catch (const nlopt::roundoff_limited&) {
      result = "ROUNDOFF_LIMITED";
    } catch (const std::exception& e) {
      if (!error_) throw std::runtime_error(std::string("NLopt (") + algorithm + "): " + e.what());
    }
    if (error_) std::rethrow_exception(error_);
    if (progress_) std::fprintf(stderr, "\n");
    return result;
  }

  std::size_t evaluations() const { return evals_; }

 private:
  std::size_t constraint_count() const {
    return 4 + (ev_.spec().max_tilt ? 1 : 0) + (effort_bound_ ? 1 : 0);
  }

  static std::string result_text(nlopt::result r) {
    switch (r) {
      case nlopt::SUCCESS: return "SUCCESS";
      case nlopt::STOPVAL_REACHED: return "STOPVAL_REACHED";
      case nlopt::FTOL_REACHED: return "FTOL_REACHED";
      case nlopt::XTOL_REACHED: return "XTOL_REACHED";
      case nlopt::MAXEVAL_REACHED: return "MAXEVAL_REACHED";
      case nlopt::MAXTIME_REACHED: return "MAXTIME_REACHED";
      default: return "NLOPT_RESULT_" + std::to_string(static_cast<int>(r));
    }
  }

  /// The evaluation at unit point u (cached: NLopt asks for f and c at the same point).
  const Evaluation* at(const double* u, std::size_t n) {
    std::vector<double> key(u, u + n);
    if (const auto it = cache_.find(key); it != cache_.end()) return &history_[it->second].e;
    if (evals_ >= budget_) {
      stopped_for_budget_ = true;
      throw nlopt::forced_stop();
    }
    std::vector<double> x(n);
    for (std::size_t j = 0; j < n; ++j) x[j] = ev_.vars()[j].from_unit(u[j]);
    Evaluation e = ev_.evaluate(x, effort_bound_);
    ++evals_;
    history_.push_back({history_.size() + 1, name_, std::move(e)});
    cache_[key] = history_.size() - 1;
    if (progress_) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& h : history_)
        if (h.e.feasible()) best = std::min(best, h.e.objective);
      std::fprintf(stderr, "\roptimize %s: %zu/%zu evaluations, best feasible objective %s   ", name_.c_str(),
                   evals_, budget_, g4(best).c_str());
      std::fflush(stderr);
    }
    return &history_.back().e;
  }

  static double objective_cb(unsigned n, const double* u, double* grad, void* data) {
    auto* self = static_cast<Phase*>(data);
    (void)grad;  // derivative-free algorithms only
    try {
      const Evaluation* e = self->at(u, n);
      return self->time_only_ ? e->time_agg : e->objective;
    } catch (const nlopt::forced_stop&) {
      throw;
    } catch (...) {
      if (!self->error_) self->error_ = std::current_exception();
      throw nlopt::forced_stop();
    }
  }

  static void constraint_cb(unsigned m, double* c, unsigned n, const double* u, double* grad, void* data) {
    auto* self = static_cast<Phase*>(data);
    (void)grad;
    try {
      const Evaluation* e = self->at(u, n);
      for (unsigned i = 0; i < m; ++i) c[i] = nlopt_value(e->c[i]);
    } catch (const nlopt::forced_stop&) {
      throw;
    } catch (...) {
      if (!self->error_) self->error_ = std::current_exception();
      throw nlopt::forced_stop();
    }
  }

  SetEvaluator& ev_;
  std::vector<HistoryRow>& history_;
  Cache& cache_;
  std::string name_;
  std::size_t budget_;
  std::optional<double> effort_bound_;
  bool time_only_, progress_;
  std::size_t evals_ = 0;
  bool stopped_for_budget_ = false;
  std::exception_ptr error_;
};

/// Index into history of the best row of the given phases: the lowest objective (or, with
/// time_only, aggregated time) among feasible rows, the earliest on ties; if none is feasible, the
/// least violation. Precondition: some row matches.
std::size_t best_row(const std::vector<HistoryRow>& history, const std::vector<std::string>& phases,
                     bool time_only = false) {
  std::optional<std::size_t> best;
  const auto in = [&](const HistoryRow& h) {
    return phases.empty() || std::find(phases.begin(), phases.end(), h.phase) != phases.end();
  };
  const auto score = [&](const Evaluation& e) { return time_only ? e.time_agg : e.objective; };
  for (std::size_t i = 0; i < history.size(); ++i) {
    if (!in(history[i])) continue;
    const Evaluation& e = history[i].e;
    if (!best) {
      best = i;
      continue;
    }
    const Evaluation& b = history[*best].e;
    if (e.feasible() != b.feasible()) {
      if (e.feasible()) best = i;
    } else if (e.feasible() ? score(e) < score(b) : e.violation() < b.violation()) {
      best = i;
    }
  }
  return *best;
}

std::string history_header(const std::vector<Variable>& vars, const std::vector<std::string>& cnames) {
  std::string h = "eval,phase";
  for (const auto& v : vars) h += "," + v.name;
  h += ",objective,time_term,effort_term,time,effort,settled,flights";
  for (const auto& c : cnames) h += "," + c;
  h += ",feasible,best_objective\n";
  return h;
}

std::string history_csv(const std::vector<HistoryRow>& history, const std::vector<Variable>& vars,
                        const std::vector<std::string>& cnames) {
  std::string out = history_header(vars, cnames);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& h : history) {
    const Evaluation& e = h.e;
    const bool pareto = h.phase.rfind("pareto", 0) == 0;
    if (e.feasible() && !pareto) best = std::min(best, e.objective);
    out += std::to_string(h.index) + "," + h.phase;
    for (const double x : e.x) out += "," + num(x);
    out += "," + num(e.objective) + "," + num(e.time_term) + "," + num(e.effort_term) + "," + num(e.time_agg) +
           "," + num(e.effort_agg) + "," + std::to_string(e.settled) + "," + std::to_string(e.flights.size());
    for (std::size_t k = 0; k < cnames.size(); ++k) out += "," + (k < e.c.size() ? num(e.c[k]) : std::string());
    out += std::string(",") + (e.feasible() ? "1" : "0") + "," + (std::isfinite(best) ? num(best) : std::string());
    out += "\n";
  }
  return out;
}

std::string flights_csv_header() {
  return "flight,scenario,seed,status,met_target,time_to_target,time,effort,objective,band_violation,min_w2,"
         "min_r33,max_tilt_deg\n";
}
std::string flight_csv_row(const Flight& f, const FlightResult& r, const ObjectiveSpec& o) {
  return f.name + "," + f.scenario + "," + std::to_string(f.cfg.sim.seed) + "," + r.status + "," +
         (r.met ? "1" : "0") + "," + (r.time_to_target ? num(*r.time_to_target) : std::string()) + "," +
         num(r.time) + "," + num(r.effort) + "," + num(r.objective(o)) + "," + num(r.band) + "," + num(r.min_w2) +
         "," + num(r.min_r33) + "," + num(r.max_tilt) + "\n";
}

/// best.ini: the decision variables at the best point, grouped by section, with comments saying
/// where they come from; `varp simulate --config best.ini` and `varp reproduce --config best.ini`
/// apply them on top of each scenario.
std::string best_ini(const std::vector<Variable>& vars, const Evaluation& e, const Config& base,
                     const std::string& algorithm, std::size_t index) {
  std::string s = "# varp optimize: the best " + std::string(e.feasible() ? "feasible " : "(INFEASIBLE) ") +
                  "point, evaluation " + std::to_string(index) + " of history.csv, objective " + num(e.objective) +
                  "\n# algorithm " + algorithm + ", controller.law = " + base.controller.law +
                  ", controller.plant = " + base.controller.plant + "\n# (apply with --config; the law and "
                  "plant are not set here)\n";
  std::map<std::string, std::vector<std::size_t>> by_section;
  std::vector<std::string> order;
  for (std::size_t j = 0; j < vars.size(); ++j) {
    const std::string sec = vars[j].spec->section();
    if (!by_section.count(sec)) order.push_back(sec);
    by_section[sec].push_back(j);
  }
  for (const auto& sec : order) {
    s += "\n[" + sec + "]\n";
    for (const std::size_t j : by_section[sec])
      s += "# " + vars[j].spec->doc + "; start " + num(vars[j].start) + "\n" + vars[j].spec->key() + " = " +
           num(e.x[j]) + "\n";
  }
  return s;
}

struct Aggregates {
  double objective, time, effort, worst_band;
  std::size_t settled, feasible_flights, n;
};
Aggregates summarise(const std::vector<FlightResult>& rs, const ObjectiveSpec& o, double w_min) {
  const Evaluation e = aggregate({}, rs, o, w_min, std::nullopt);
  Aggregates a{e.objective, e.time_agg, e.effort_agg, e.c[0], e.settled, 0, rs.size()};
  for (const auto& r : rs)
    a.feasible_flights += r.band <= 0.0 && r.min_w2 >= 0.0 && r.min_r33 > 0.0 && r.status == "ok" &&
                          (!o.max_tilt || r.max_tilt <= *o.max_tilt);
  return a;
}

}  // namespace

int run_optimize(const std::vector<std::string>& args) {
  return cli::guarded("optimize", [&]() -> int {
    cli::RunCommand cmd(
        "optimize", "--out DIR [--params P[=LO:HI],...] [--scenarios S,...] [--algorithm A] [--budget N] [options]",
        "Search controller parameters (default: the VARP gains of controller.law) with NLopt for the\n"
        "least w_t * time + w_e * integrated effort over a scenario set (catalog scenarios and random-\n"
        "initial-condition flights with fixed seeds), subject to every allocated rotor speed staying in\n"
        "[vehicle.w_min, vehicle.w_max], w^2 >= 0, R33 > 0, no stopped flight and optionally a tilt\n"
        "bound. The start is the base configuration (defaults, --config, parameter flags). Writes\n"
        "DIR/history.csv, best.ini, best_flights.csv, validation.csv, validation.md, optimize.md,\n"
        "summary.json, config.ini, manifest.json (and pareto.csv with --pareto K). README \"Optimisation\".");
    cmd.own_options().add_options()
        ("params", po::value<std::string>()->value_name("P[=LO:HI],..."),
         "decision variables (numeric parameters) with optional bounds; default: the gains of "
         "controller.law with the bounds of README \"Optimisation\"")
        ("linear", po::value<std::string>()->default_value("")->value_name("P,..."),
         "variables searched on a linear scale (default: log scale where LO > 0)")
        ("scenarios", po::value<std::string>()->default_value("all")->value_name("S,..."),
         "catalog scenarios of the set: a comma-separated list, 'all' or 'none'")
        ("random", po::value<std::size_t>()->default_value(0)->value_name("N"),
         "also N random-initial-condition flights (seeds derive_seed(--seed, i))")
        ("random-scenario", po::value<std::string>()->default_value("horizontal")->value_name("S"),
         "catalog scenario the random flights (search and validation) start from")
        ("validate", po::value<std::size_t>()->default_value(20)->value_name("N"),
         "held-out random flights to validate start and best on (seeds derive_seed(--seed, 1000000 + i))")
        ("algorithm", po::value<std::string>()->default_value("GN_ISRES+LN_COBYLA")->value_name("A"),
         ("NLopt algorithm: " + algorithm_list()).c_str())
        ("budget", po::value<long long>()->default_value(300)->value_name("N"),
         "evaluations of the scenario set (search and polish)")
        ("max-time", po::value<double>()->default_value(0.0)->value_name("S"),
         "wall-clock limit of the search in seconds (0 = none; a run stopped by it is not reproducible)")
        ("population", po::value<std::size_t>()->default_value(0)->value_name("N"),
         "GN_ISRES population (0 = NLopt's default, 20 (n + 1))")
        ("w-time", po::value<double>()->default_value(1.0)->value_name("W"), "weight w_t of the time measure (1/s)")
        ("w-effort", po::value<double>()->default_value(10.0)->value_name("W"),
         "weight w_e of the integrated effort (s/rad)")
        ("aggregate", po::value<std::string>()->default_value("mean")->value_name("A"),
         "mean | worst: how flights combine into the objective")
        ("time-measure", po::value<std::string>()->default_value("settling")->value_name("M"),
         "settling (time to target, with the miss penalty) | itae (int t |q_t - q| dt, smooth)")
        ("max-tilt", po::value<double>()->value_name("DEG"), "also constrain the tilt to at most DEG degrees")
        ("pareto", po::value<std::size_t>()->default_value(0)->value_name("K"),
         "K epsilon-constraint levels of the effort (time against effort) into pareto.csv")
        ("pareto-range", po::value<std::string>()->default_value("0.5:1.5")->value_name("LO:HI"),
         "effort bounds of the levels, as multiples of the best point's effort")
        ("pareto-budget", po::value<long long>()->default_value(60)->value_name("N"),
         "evaluations per Pareto level (LN_COBYLA from the best point)");
    study::add_common_options(cmd.own_options());
    if (!cmd.parse(args)) return cli::exit_ok;
    const po::variables_map& vm = cmd.vm();
    if (vm.count("scenario"))
      throw ConfigError("--scenario: not used by optimize (use --scenarios and --random-scenario)");
    const study::CommonStudyOptions common = study::read_common_options(vm);
    const fs::path out = cmd.require_out();

    // Options.
    const std::string algorithm(trim(vm["algorithm"].as<std::string>()));
    if (std::none_of(algorithms().begin(), algorithms().end(), [&](const AlgorithmSpec& a) { return a.name == algorithm; }))
      throw ConfigError("--algorithm: unknown algorithm '" + algorithm + "' (valid: " + algorithm_list() + ")");
    const long long budget_ll = vm["budget"].as<long long>();
    if (budget_ll < 1) throw ConfigError("--budget: must be at least 1 evaluation, got " + std::to_string(budget_ll));
    const auto budget = static_cast<std::size_t>(budget_ll);
    const double max_time = vm["max-time"].as<double>();
    if (!(max_time >= 0.0) || !std::isfinite(max_time))
      throw ConfigError("--max-time: must be 0 (none) or a positive number of seconds");
    ObjectiveSpec spec;
    spec.w_t = vm["w-time"].as<double>();
    spec.w_e = vm["w-effort"].as<double>();
    if (!(spec.w_t >= 0.0) || !std::isfinite(spec.w_t)) throw ConfigError("--w-time: must be finite and >= 0");
    if (!(spec.w_e >= 0.0) || !std::isfinite(spec.w_e)) throw ConfigError("--w-effort: must be finite and >= 0");
    if (spec.w_t == 0.0 && spec.w_e == 0.0) throw ConfigError("--w-time, --w-effort: both weights are 0");
    const std::string aggregate_name(trim(vm["aggregate"].as<std::string>()));
    if (aggregate_name != "mean" && aggregate_name != "worst")
      throw ConfigError("--aggregate: expected mean or worst, got '" + aggregate_name + "'");
    spec.worst = aggregate_name == "worst";
    const std::string measure(trim(vm["time-measure"].as<std::string>()));
    if (measure != "settling" && measure != "itae")
      throw ConfigError("--time-measure: expected settling or itae, got '" + measure + "'");
    spec.itae = measure == "itae";
    if (vm.count("max-tilt")) {
      spec.max_tilt = vm["max-tilt"].as<double>();
      if (!(*spec.max_tilt > 0.0 && *spec.max_tilt < 180.0)) throw ConfigError("--max-tilt: must be in (0, 180) degrees");
    }
    const std::size_t n_pareto = vm["pareto"].as<std::size_t>();
    if (n_pareto > 100) throw ConfigError("--pareto: at most 100 levels");
    const long long pareto_budget_ll = vm["pareto-budget"].as<long long>();
    if (n_pareto > 0 && pareto_budget_ll < 1) throw ConfigError("--pareto-budget: must be at least 1 evaluation");
    double pareto_lo = 0.5, pareto_hi = 1.5;
    {
      const std::string r = vm["pareto-range"].as<std::string>();
      const std::size_t colon = r.find(':');
      if (colon == std::string::npos) throw ConfigError("--pareto-range: expected LO:HI, got '" + r + "'");
      pareto_lo = parse_number(r.substr(0, colon), "--pareto-range");
      pareto_hi = parse_number(r.substr(colon + 1), "--pareto-range");
      if (!(pareto_lo > 0.0 && pareto_lo <= pareto_hi))
        throw ConfigError("--pareto-range: need 0 < LO <= HI, got '" + r + "'");
    }
    const std::size_t n_random = vm["random"].as<std::size_t>();
    const std::size_t n_validate = vm["validate"].as<std::size_t>();
    if (n_random > kMaxRandom) throw ConfigError("--random: at most " + std::to_string(kMaxRandom) + " flights");
    if (n_validate > kMaxRandom) throw ConfigError("--validate: at most " + std::to_string(kMaxRandom) + " flights");

    // The base configuration, the variables and their start point.
    Config base;
    cli::apply_overrides(base, vm);
    validate(base);
    const std::vector<std::string> linear = split_list(vm["linear"].as<std::string>(), ',');
    const std::string params_text =
        vm.count("params") ? vm["params"].as<std::string>() : join(default_params(base.controller.law), ",");
    const std::vector<Variable> vars = parse_variables(params_text, base, linear);

    // The scenario set.
    const auto scenario_config = [&](const std::string& name, const char* opt) {
      Config c = cli::scenario_with_overrides(name, vm, opt);
      for (const auto& v : vars) *v.spec->number(c) = v.start;  // the start point everywhere
      return c;
    };
    std::vector<std::string> scenarios;
    const std::string stext(trim(vm["scenarios"].as<std::string>()));
    if (stext == "all") {
      for (const auto& s : scenario_catalog()) scenarios.push_back(s.name);
    } else if (stext != "none") {
      for (const auto& s : split_list(stext, ','))
        if (std::find(scenarios.begin(), scenarios.end(), s) == scenarios.end()) scenarios.push_back(s);
    }
    std::vector<Flight> flights;
    for (const auto& s : scenarios) flights.push_back({s, s, scenario_config(s, "--scenarios")});
    const std::string rscenario = vm["random-scenario"].as<std::string>();
    const auto random_flights = [&](std::size_t count, std::uint64_t offset, const char* tag) {
      std::vector<Flight> fs_;
      if (count == 0) return fs_;
      const Config rc = scenario_config(rscenario, "--random-scenario");
      for (std::size_t i = 0; i < count; ++i) {
        Flight f{rscenario + "/" + tag + std::to_string(i), rscenario, rc};
        f.cfg.init.random = true;
        f.cfg.sim.seed = derive_seed(common.seed, offset + i);
        fs_.push_back(std::move(f));
      }
      return fs_;
    };
    for (auto& f : random_flights(n_random, 0, "rand")) flights.push_back(std::move(f));
    if (flights.empty())
      throw ConfigError("--scenarios: the scenario set is empty (no catalog scenario and --random 0)");
    const std::vector<Flight> held_out = random_flights(n_validate, kValidationOffset, "val");
    for (const auto& f : flights) validate(f.cfg);
    for (const auto& f : held_out) validate(f.cfg);
    OutputDir::check(out);  // refuse a bad --out before any flight

    if (base.controller.plant == "rotors" && base.vehicle.motor_tau > 0.0 &&
        base.vehicle.rotor_spin == RotorSpin::paper && !cmd.quiet())
      std::cerr << "varp optimize: warning: rotors plant with motor lag and vehicle.rotor_spin=paper: eq. (26)'s spin "
                   "signs make yaw unstable at hover for every law (README \"Plants and control laws\"); "
                   "--vehicle.rotor_spin=physical is the physical convention\n";

    // The search.
    const bool progress = !cmd.quiet() && study::is_root() && ::isatty(2);
    nlopt::srand(static_cast<unsigned long>(common.seed));
    SetEvaluator ev(flights, vars, spec, common.jobs, base.vehicle.w_min);
    std::vector<HistoryRow> history;
    std::vector<double> u0;
    for (const auto& v : vars) u0.push_back(v.to_unit(v.start));
    const auto wall0 = std::chrono::steady_clock::now();
    std::vector<std::pair<std::string, std::string>> results;  // phase, NLopt result
    // The start point first: evaluation 1 is always the base configuration.
    Phase::Cache cache;
    {
      std::vector<double> x0;
      for (const auto& v : vars) x0.push_back(v.start);
      history.push_back({1, "start", ev.evaluate(x0, std::nullopt)});
      cache[u0] = 0;
    }
    const std::size_t search_budget = budget > 1 ? budget - 1 : 0;
    if (search_budget > 0) {
      const std::size_t population = vm["population"].as<std::size_t>();
      if (algorithm == "GN_ISRES+LN_COBYLA") {
        const std::size_t global_budget = std::max<std::size_t>(1, (search_budget * 6 + 9) / 10);
        Phase g(ev, history, cache, "global", global_budget, std::nullopt, false, progress);
        results.emplace_back("global", g.run("GN_ISRES", u0, max_time, population));
        const std::size_t local_budget = search_budget - g.evaluations();
        if (local_budget > 0) {
          std::vector<double> ub;
          const Evaluation& b = history[best_row(history, {})].e;
          for (std::size_t j = 0; j < vars.size(); ++j) ub.push_back(vars[j].to_unit(b.x[j]));
          const double left =
              max_time > 0.0 ? max_time - std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() : 0.0;
          if (max_time <= 0.0 || left > 0.0) {
            Phase l(ev, history, cache, "local", local_budget, std::nullopt, false, progress);
            results.emplace_back("local", l.run("LN_COBYLA", ub, max_time > 0.0 ? left : 0.0, 0));
          }
        }
      } else {
        Phase p(ev, history, cache, "search", search_budget, std::nullopt, false, progress);
        results.emplace_back("search", p.run(algorithm, u0, max_time, population));
      }
    }
    const std::size_t search_evals = history.size();
    const std::size_t ibest = best_row(history, {});
    const Evaluation best = history[ibest].e;
    const Evaluation start = history.front().e;

    // Pareto front: minimise the aggregated time subject to the constraints and effort <= eps_k.
    struct ParetoPoint {
      std::size_t level;
      double bound;
      std::size_t row;
    };
    std::vector<ParetoPoint> pareto;
    std::size_t pareto_missing = 0;
    if (n_pareto > 0) {
      std::vector<double> ub;
      for (std::size_t j = 0; j < vars.size(); ++j) ub.push_back(vars[j].to_unit(best.x[j]));
      for (std::size_t k = 0; k < n_pareto; ++k) {
        const double f = n_pareto == 1 ? pareto_lo
                                       : pareto_lo + (pareto_hi - pareto_lo) * static_cast<double>(k) /
                                                         static_cast<double>(n_pareto - 1);
        const double bound = f * best.effort_agg;
        const std::string name = "pareto" + std::to_string(k + 1);
        Phase::Cache level_cache;
        Phase p(ev, history, level_cache, name, static_cast<std::size_t>(pareto_budget_ll), bound, true, progress);
        results.emplace_back(name, p.run("LN_COBYLA", ub, 0.0, 0));
        const std::size_t r = best_row(history, {name}, true);
        if (history[r].e.feasible())
          pareto.push_back({k + 1, bound, r});
        else
          ++pareto_missing;
      }
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();

    // Validation on held-out flights.
    std::vector<FlightResult> val_start, val_best;
    if (!held_out.empty()) {
      val_start = ev.fly(held_out, start.x);
      val_best = ev.fly(held_out, best.x);
    }

    if (study::is_root()) {
      const std::vector<std::string> cnames = constraint_names(spec, n_pareto > 0);
      OutputDir dir(out);
      std::vector<std::string> files{"history.csv", "best.ini", "best_flights.csv", "optimize.md", "summary.json"};
      write_file_atomic(dir.path() / "history.csv", history_csv(history, vars, cnames));
      write_file_atomic(dir.path() / "best.ini", best_ini(vars, best, base, algorithm, history[ibest].index));
      {
        std::string csv = flights_csv_header();
        for (std::size_t i = 0; i < flights.size(); ++i) csv += flight_csv_row(flights[i], best.flights[i], spec);
        write_file_atomic(dir.path() / "best_flights.csv", csv);
      }
      const Aggregates vs = summarise(val_start, spec, base.vehicle.w_min);
      const Aggregates vb = summarise(val_best, spec, base.vehicle.w_min);
      std::string val_md;
      if (!held_out.empty()) {
        files.push_back("validation.csv");
        files.push_back("validation.md");
        std::string csv = "gains," + flights_csv_header();
        for (std::size_t i = 0; i < held_out.size(); ++i) csv += "start," + flight_csv_row(held_out[i], val_start[i], spec);
        for (std::size_t i = 0; i < held_out.size(); ++i) csv += "best," + flight_csv_row(held_out[i], val_best[i], spec);
        write_file_atomic(dir.path() / "validation.csv", csv);
        val_md = "Held-out flights: " + std::to_string(held_out.size()) + " random-initial-condition flights of " +
                 rscenario + " (seeds derive_seed(" + std::to_string(common.seed) + ", " +
                 std::to_string(kValidationOffset) + " + i), not used in the search).\n\n"
                 "| gains | objective (" + aggregate_name + ") | settled | mean time (" + measure +
                 ") | mean effort (rad/s) | worst band violation (rad/s) | flights within limits |\n"
                 "|---|---|---|---|---|---|---|\n";
        const auto line = [&](const char* name, const Aggregates& a) {
          return std::string("| ") + name + " | " + g4(a.objective) + " | " + std::to_string(a.settled) + "/" +
                 std::to_string(a.n) + " | " + g4(a.time) + " | " + g4(a.effort) + " | " + g4(a.worst_band) + " | " +
                 std::to_string(a.feasible_flights) + "/" + std::to_string(a.n) + " |\n";
        };
        val_md += line("start", vs) + line("best", vb);
        write_file_atomic(dir.path() / "validation.md", val_md);
      }
      if (n_pareto > 0) {
        files.push_back("pareto.csv");
        std::string csv = "level,effort_bound,time,effort,objective,eval";
        for (const auto& v : vars) csv += "," + v.name;
        csv += "\n";
        for (const auto& p : pareto) {
          const Evaluation& e = history[p.row].e;
          csv += std::to_string(p.level) + "," + num(p.bound) + "," + num(e.time_agg) + "," + num(e.effort_agg) + "," +
                 num(e.objective) + "," + std::to_string(history[p.row].index);
          for (const double x : e.x) csv += "," + num(x);
          csv += "\n";
        }
        write_file_atomic(dir.path() / "pareto.csv", csv);
      }
      const double evals_per_s = ev.seconds() > 0.0 ? static_cast<double>(ev.count()) / ev.seconds() : 0.0;
      // optimize.md: the short report.
      {
        std::string md = "# varp optimize\n\n";
        md += "Law " + base.controller.law + " on the " + base.controller.plant + " plant; " +
              std::to_string(flights.size()) + " flights per evaluation (" + join(scenarios) +
              (n_random ? (scenarios.empty() ? "" : ", ") + std::to_string(n_random) + " random" : std::string()) +
              "). Objective: " + aggregate_name + " of " + g4(spec.w_t) + " x " + measure + " + " + g4(spec.w_e) +
              " x integrated effort. Algorithm " + algorithm + ", " + std::to_string(search_evals) +
              " evaluations (budget " + std::to_string(budget) + ", an upper bound: NLopt may stop earlier), seed " + std::to_string(common.seed) + ".\n\n";
        md += std::string("Best point: evaluation ") + std::to_string(history[ibest].index) + ", " +
              (best.feasible() ? "feasible" : "**infeasible** (no feasible point found)") + ".\n\n";
        md += "| parameter | bounds | scale | start | best |\n|---|---|---|---|---|\n";
        for (std::size_t j = 0; j < vars.size(); ++j)
          md += "| " + vars[j].name + " | [" + g4(vars[j].lo) + ", " + g4(vars[j].hi) + "] | " +
                (vars[j].log ? "log" : "linear") + " | " + g4(start.x[j]) + " | " + g4(best.x[j]) + " |\n";
        md += "\n| point | objective | time term | effort term | settled | worst band violation (rad/s) | feasible |\n"
              "|---|---|---|---|---|---|---|\n";
        const auto pline = [&](const char* name, const Evaluation& e) {
          return std::string("| ") + name + " | " + g4(e.objective) + " | " + g4(e.time_term) + " | " +
                 g4(e.effort_term) + " | " + std::to_string(e.settled) + "/" + std::to_string(e.flights.size()) +
                 " | " + g4(e.c[0]) + " | " + (e.feasible() ? "yes" : "no") + " |\n";
        };
        md += pline("start", start) + pline("best", best) + "\n";
        if (!val_md.empty()) md += "## Validation\n\n" + val_md + "\n";
        if (n_pareto > 0)
          md += "## Pareto front\n\n" + std::to_string(pareto.size()) + " of " + std::to_string(n_pareto) +
                " effort levels have a feasible point (pareto.csv).\n\n";
        md += "Throughput: " + g4(evals_per_s) + " evaluations per second (" + std::to_string(flights.size()) +
              " flights each, --jobs " + std::to_string(study::resolve_jobs(common.jobs)) + ", " +
              std::to_string(study::mpi_size()) + " rank(s)).\n";
        write_file_atomic(dir.path() / "optimize.md", md);
      }
      {
        JsonWriter j;
        j.begin_object();
        j.key("algorithm").value(algorithm).key("budget").value(budget).key("seed").value(common.seed);
        j.key("evaluations").value(search_evals).key("evaluations_total").value(history.size());
        j.key("flights").value(flights.size());
        j.key("nlopt_results").begin_object();
        for (const auto& [phase, r] : results) j.key(phase).value(r);
        j.end_object();
        j.key("feasible").value(best.feasible()).key("best_eval").value(history[ibest].index);
        j.key("start_objective").value(start.objective).key("best_objective").value(best.objective);
        j.key("start_feasible").value(start.feasible());
        j.key("start_time_term").value(start.time_term).key("best_time_term").value(best.time_term);
        j.key("start_effort_term").value(start.effort_term).key("best_effort_term").value(best.effort_term);
        j.key("best").begin_object();
        for (std::size_t k = 0; k < vars.size(); ++k) j.key(vars[k].name).value(best.x[k]);
        j.end_object();
        j.key("constraints").begin_object();
        for (std::size_t k = 0; k < best.c.size(); ++k) j.key(cnames[k]).value(best.c[k]);
        j.end_object();
        if (!held_out.empty()) {
          j.key("validation").begin_object();
          j.key("flights").value(held_out.size());
          j.key("start_objective").value(vs.objective).key("best_objective").value(vb.objective);
          j.key("start_settled").value(vs.settled).key("best_settled").value(vb.settled);
          j.end_object();
        }
        if (n_pareto > 0) j.key("pareto_points").value(pareto.size()).key("pareto_levels_without_feasible").value(pareto_missing);
        // Measurements (machine-dependent; not part of the reproducible results).
        j.key("timing").begin_object();
        j.key("wall_s").value(wall).key("evaluation_s").value(ev.seconds());
        j.key("evaluations_per_s").value(evals_per_s).key("jobs").value(study::resolve_jobs(common.jobs));
        j.key("ranks").value(study::mpi_size());
        j.end_object();
        j.end_object();
        write_file_atomic(dir.path() / "summary.json", j.str());
      }
      files.push_back("config.ini");
      files.push_back("manifest.json");
      write_file_atomic(dir.path() / "config.ini", to_ini(base));
      const auto cf = cmd.config_file();
      write_file_atomic(dir.path() / "manifest.json", manifest_json("optimize", base, files, cf ? cf->string() : std::string()));
      dir.commit();
      if (!best.feasible())
        std::cerr << "varp optimize: warning: no feasible point found in " << search_evals
                  << " evaluations; best.ini holds the least violation (" << g4(best.violation()) << ")\n";
      if (!cmd.quiet())
        std::cout << "optimize: " << search_evals << " evaluations, objective " << g4(start.objective) << " -> "
                  << g4(best.objective) << (best.feasible() ? " (feasible)" : " (infeasible)") << ", "
                  << g4(evals_per_s) << " evaluations/s; wrote " << dir.final_path().string() << "\n";
    }
    return cli::exit_ok;
  });
}

}  // namespace varp
