// write_optimize (optimize.hpp): history.csv, best.ini, best_config.ini, best_flights.csv,
// validation.csv, validation.md, pareto.csv, optimize.md, summary.json, config.ini, manifest.json.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "varp/sim/files.hpp"
#include "varp/sim/json_writer.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/replay_ini.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/engine/output_dir.hpp"
#include "varp/studies/optimize/optimize.hpp"
#include "varp/studies/stability/settling_floor.hpp"

namespace varp::studies {

namespace {

/// Append ",text" (appending in place: `"," + format_number(x)` trips a false -Wrestrict of g++ 12).
void field(std::string& out, const std::string& text) {
  out += ',';
  out += text;
}

std::string history_header(const OptimizeResult& r) {
  std::string h = "eval,phase";
  for (const auto& v : r.variables) h += "," + v.name;
  h += ",objective,time_term,effort_term,time,effort,settled,flights";
  for (const auto& c : r.constraint_names) h += "," + c;
  h += ",feasible,best_objective\n";
  return h;
}

/// Every evaluation; best_objective is the running best feasible objective of the search (the
/// Pareto levels minimise the time and do not enter it).
std::string history_csv(const OptimizeResult& r) {
  std::string out = history_header(r);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& h : r.history) {
    const Evaluation& e = h.e;
    const bool pareto = h.phase.rfind("pareto", 0) == 0;
    if (e.feasible() && !pareto) best = std::min(best, e.objective);
    out += std::to_string(h.index);
    field(out, h.phase);
    for (const double x : e.x) field(out, format_number(x));
    for (const double v : {e.objective, e.time_term, e.effort_term, e.time_agg, e.effort_agg}) field(out, format_number(v));
    field(out, std::to_string(e.settled));
    field(out, std::to_string(e.flights.size()));
    for (std::size_t k = 0; k < r.constraint_names.size(); ++k) field(out, k < e.c.size() ? format_number(e.c[k]) : "");
    field(out, e.feasible() ? "1" : "0");
    field(out, std::isfinite(best) ? format_number(best) : "");
    out += '\n';
  }
  return out;
}

/// Whether a flight of the search has obstacles: the flights' files then have a min_clearance
/// column (obstacle-free runs keep their columns).
bool with_obstacles(const OptimizeResult& r) {
  for (const Flight& f : r.set.flights)
    if (f.cfg.obstacles.any()) return true;
  return false;
}

std::string flights_csv_header(bool clearance) {
  return std::string("flight,scenario,seed,status,met_target,time_to_target,time,effort,objective,band_violation,min_w2,"
                     "min_r33,max_tilt_deg") + (clearance ? ",min_clearance\n" : "\n");
}

std::string flight_csv_row(const Flight& f, const FlightResult& r, const ObjectiveSpec& o, bool clearance) {
  return f.name + "," + f.scenario + "," + std::to_string(f.cfg.sim.seed) + "," + to_string(r.status) + "," +
         (r.met ? "1" : "0") + "," + (r.time_to_target ? format_number(*r.time_to_target) : std::string()) + "," +
         format_number(r.time) + "," + format_number(r.effort) + "," + format_number(r.objective(o)) + "," + format_number(r.band) + "," + format_number(r.min_w2) +
         "," + format_number(r.min_r33) + "," + format_number(r.max_tilt) +
         (clearance ? "," + format_number(r.clearance) : std::string()) + "\n";
}

/// The settling floor of flight i at the best point (settling_floor.hpp): the paper's law only
/// (the other laws feed the velocity back, so drag does not bound them), with a drag in every axis.
std::optional<double> best_floor(const OptimizeResult& r, std::size_t i) {
  Config c = r.set.searched()[i].cfg;
  for (std::size_t j = 0; j < r.variables.size(); ++j) r.variables[j].set(c, r.best_evaluation().x[j]);
  if (c.controller.law != "double-varp" || !(drag_floor_rates(c).maxCoeff() < 0.0)) return std::nullopt;
  return flight_settling_floor_s(c);
}

std::string best_flights_csv(const OptimizeResult& r) {
  // flights_csv_header and flight_csv_row end in a line break: the floor column goes before it.
  std::string csv = flights_csv_header(with_obstacles(r));
  csv.pop_back();
  csv += ",settling_floor\n";
  const auto& flights = r.set.searched();
  for (std::size_t i = 0; i < flights.size(); ++i) {
    csv += flight_csv_row(flights[i], r.best_evaluation().flights[i], r.options.objective, with_obstacles(r));
    csv.pop_back();
    const auto floor = best_floor(r, i);
    field(csv, floor ? format_number(*floor) : std::string());
    csv += '\n';
  }
  return csv;
}

/// The best point's flights against their floors: how many have one, their mean floor, the mean
/// time term of the same flights, and the settled flight closest to (or below) its floor.
struct FloorSummary {
  std::size_t flights = 0;
  double mean_floor_s = 0.0, mean_time_s = 0.0;
  double min_ratio = INFINITY;
  std::string min_ratio_flight;
};

std::optional<FloorSummary> floor_summary(const OptimizeResult& r) {
  FloorSummary f;
  for (std::size_t i = 0; i < r.set.searched().size(); ++i) {
    const auto floor = best_floor(r, i);
    if (!floor) continue;
    const FlightResult& fr = r.best_evaluation().flights[i];
    ++f.flights;
    f.mean_floor_s += *floor;  // 0 for a flight that starts within the tolerance
    f.mean_time_s += fr.time;
    if (*floor > 0.0 && fr.time_to_target && *fr.time_to_target / *floor < f.min_ratio) {
      f.min_ratio = *fr.time_to_target / *floor;
      f.min_ratio_flight = r.set.searched()[i].name;
    }
  }
  if (f.flights == 0) return std::nullopt;
  f.mean_floor_s /= static_cast<double>(f.flights);
  f.mean_time_s /= static_cast<double>(f.flights);
  return f;
}

std::string md_floor(const OptimizeResult& r) {
  const auto f = floor_summary(r);
  if (!f) return "";
  std::string md = "## Settling floor\n\nThe paper's law has no velocity feedback in the position channel: "
                   "at hover drag alone damps its slowest modes, at best at -Gamma/(2M) per channel, so a "
                   "flight from d0 to within sim.arrive_tol takes about ln(d0/tol)/|rate| at least, whatever "
                   "the gains (a linear estimate; docs/studies/stability.md). Over the " +
                   text::count(f->flights, "flight") + " with a floor, the floors average " +
                   report_number(f->mean_floor_s) + " s";
  if (r.options.objective.measure == TimeMeasure::settling)
    md += " and the best point's mean time measure of those flights is " + report_number(f->mean_time_s) + " s";
  if (std::isfinite(f->min_ratio))
    md += "; the settled flight closest to its floor is " + f->min_ratio_flight + " at " +
          text_number(f->min_ratio, 3) + " x its floor (the tested margin: every flight at least " +
          text_number(1.0 - kFloorMargin, 3) + " x)";
  return md + ".\n\n";
}

void json_floor(JsonWriter& j, const OptimizeResult& r) {
  const auto f = floor_summary(r);
  if (!f) return;
  j.key("settling_floor").begin_object();
  const Vec3 rates = drag_floor_rates(r.base);
  j.key("drag_floor").numbers(rates.data(), 3);
  j.key("flights").value(f->flights);
  j.key("mean_floor_s").value(f->mean_floor_s).key("mean_time_s").value(f->mean_time_s);
  // The floor of the objective's time term, where it is the mean settling time of every flight.
  const ObjectiveSpec& o = r.options.objective;
  if (f->flights == r.set.searched().size() && o.aggregate == Aggregate::mean && o.measure == TimeMeasure::settling)
    j.key("time_term_floor_s").value(f->mean_floor_s);
  if (std::isfinite(f->min_ratio)) j.key("min_ratio").value(f->min_ratio).key("min_ratio_flight").value(f->min_ratio_flight);
  j.key("margin").value(kFloorMargin);
  j.end_object();
}

/// best.ini: the decision variables at the best point, grouped by section, with comments saying
/// where they come from; `varp simulate --config best.ini` and `varp reproduce --config best.ini`
/// apply them on top of each scenario.
std::string best_ini(const OptimizeResult& r) {
  const Evaluation& e = r.best_evaluation();
  std::string s = "# varp optimize: the best " + std::string(e.feasible() ? "feasible " : "(INFEASIBLE) ") +
                  "point, evaluation " + std::to_string(r.history[r.best].index) + " of history.csv, objective " +
                  format_number(e.objective) + "\n# algorithm " + r.options.search.algorithm + ", controller.law = " +
                  r.base.controller.law + ", controller.plant = " + r.base.controller.plant +
                  "\n# (the searched values only, to apply on any configuration with --config;\n"
                  "# best_config.ini is the complete configuration the search flew)\n";
  // Gains mean nothing without their law: another law than the default goes with them.
  if (r.base.controller.law != ControllerOptions{}.law)
    s += "\n[controller]\n# the law the searched gains belong to\nlaw = " + r.base.controller.law + "\n";
  const auto& vars = r.variables;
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
      s += "# " + vars[j].spec->doc + "; start " + format_number(vars[j].start) + "\n" + vars[j].spec->key() + " = " +
           format_number(e.x[j]) + "\n";
  }
  return s;
}

/// The configuration of the search's catalog flights at the best point, without their scenario:
/// the defaults, the overrides (the flags and config files) and the best values. Every parameter
/// a scenario does not set has the value of every flight of the search.
Config best_configuration(const OptimizeResult& r) {
  Config c;
  if (r.options.set.overrides) r.options.set.overrides(c);
  Config start = c;
  for (const auto& v : r.variables) v.set(start, v.start);
  for (std::size_t j = 0; j < r.variables.size(); ++j) r.variables[j].set(c, r.best_evaluation().x[j]);
  pin_random_fields(c, start);  // the fields the search flew (scenario_set.cpp), not the best point's
  return c;
}

/// best_config.ini: best_configuration, less the scenario parameters the search did not fly with on
/// every scenario (those the overrides set and the decision variables are kept), so that
/// `varp simulate --config best_config.ini --scenario X` (the scenario first, then the file) flies
/// what the search evaluated on X.
std::string best_config_ini(const OptimizeResult& r) {
  std::vector<std::string> keep = scenario_parameters_set_by(r.options.set.overrides);
  for (const auto& v : r.variables) keep.push_back(v.spec->name);
  // The keep-out the search pinned (pin_random_fields), when every flight flew with it: a scenario
  // that sets its own (obstacle-field) keeps its own on replay.
  const Config best = best_configuration(r);
  const std::optional<double> k = best.obstacles.random_keep_out;
  const auto flew_with_k = [&](const Flight& f) { return f.cfg.obstacles.random_keep_out == k; };
  if (k && std::all_of(r.set.flights.begin(), r.set.flights.end(), flew_with_k) &&
      std::all_of(r.set.held_out.begin(), r.set.held_out.end(), flew_with_k))
    keep.push_back("obstacles.random_keep_out");
  const Evaluation& e = r.best_evaluation();
  std::string left_out;
  for (const auto& name : scenario_parameters())
    if (std::find(keep.begin(), keep.end(), name) == keep.end())
      left_out += (left_out.empty() ? "" : ", ") + name;
  const std::string header =
      "# varp optimize: the complete configuration of the search at its best " +
      std::string(e.feasible() ? "feasible " : "(INFEASIBLE) ") + "point\n# (evaluation " +
      std::to_string(r.history[r.best].index) + " of history.csv, objective " + format_number(e.objective) +
      "): the law, the plant, the vehicle,\n# the constraints, the integrator and the searched values.\n"
      "# Replay a flight of the search (its numbers are in best_flights.csv) with\n"
      "#   varp simulate --config best_config.ini --scenario X --out DIR\n"
      "# and a random flight of the set (or a held-out one, validation.csv) with\n"
      "#   varp simulate --config best_config.ini --scenario " + r.set.random_scenario +
      " --init.random=true --sim.seed=SEED --out DIR\n"
      "# The parameters a scenario sets are left to it: " + (left_out.empty() ? "(none)" : left_out) + ".\n" +
      (r.is_robust() ? "# A flight X@mK of the robust search flew under mismatch K of mismatches.csv: add\n"
                       "#   --vehicle.mass=M0*(1+d) --model.mass=M0 (the same for Jx, Jy, Jz) --vehicle.motor_tau=T\n"
                       "# with that row's values (M0: model.mass, or vehicle.mass where it is unset).\n"
                     : "");
  return replay_ini(best, keep, header);
}

std::string validation_csv(const OptimizeResult& r) {
  const auto& held_out = r.set.held_out;
  const auto& o = r.options.objective;
  const bool clearance = with_obstacles(r);
  std::string csv = "gains," + flights_csv_header(clearance);
  for (std::size_t i = 0; i < held_out.size(); ++i)
    csv += "start," + flight_csv_row(held_out[i], r.validation.start[i], o, clearance);
  for (std::size_t i = 0; i < held_out.size(); ++i)
    csv += "best," + flight_csv_row(held_out[i], r.validation.best[i], o, clearance);
  return csv;
}

std::string validation_md(const OptimizeResult& r) {
  const auto& o = r.options;
  std::string md = "Held-out flights: " + std::to_string(r.set.held_out.size()) +
                   " random-initial-condition flights of " + r.set.random_scenario + " (seeds derive_seed(" +
                   std::to_string(o.seed) + ", " + std::to_string(kValidationOffset) +
                   " + i), not used in the search).\n\n"
                   "| gains | objective (" + to_string(o.objective.aggregate) + ") | settled | mean time (" +
                   to_string(o.objective.measure) +
                   ") | mean effort (rad/s) | worst band violation (rad/s) | flights within limits |" +
                   (with_obstacles(r) ? " worst clearance (m) | collisions |\n|---|---|---|---|---|---|---|---|---|\n"
                                      : "\n|---|---|---|---|---|---|---|\n");
  const auto line = [&](const char* name, const SetSummary& a) {
    std::string l = std::string("| ") + name + " | " + report_number(a.objective) + " | " + std::to_string(a.settled) + "/" +
           std::to_string(a.n) + " | " + report_number(a.time) + " | " + report_number(a.effort) + " | " + report_number(a.worst_band) + " | " +
           std::to_string(a.within_limits) + "/" + std::to_string(a.n) + " |";
    if (with_obstacles(r))
      l += " " + (a.min_clearance ? report_number(*a.min_clearance) : std::string("-")) + " | " +
           std::to_string(a.collisions) + "/" + std::to_string(a.n) + " |";
    return l + "\n";
  };
  return md + line("start", r.validation.start_summary) + line("best", r.validation.best_summary);
}

/// mismatches.csv: the search's and the held-out mismatches, one row each, a column per dimension.
std::string mismatches_csv(const OptimizeResult& r) {
  std::string csv = "set,k,seed";
  for (const auto& d : mismatch_dimensions()) field(csv, d.name);
  csv += "\n";
  const auto rows = [&](const char* set, const std::vector<Mismatch>& ms) {
    for (const Mismatch& m : ms) {
      csv += std::string(set) + "," + std::to_string(m.index) + "," + std::to_string(m.seed);
      for (const double v : m.values) field(csv, format_number(v));
      csv += "\n";
    }
  };
  rows("search", r.set.mismatches);
  rows("held_out", r.set.held_out_mismatches);
  return csv;
}

/// robust.csv: the objective on the held-out flights of the three points, without a mismatch
/// (mismatch "none") and under each held-out mismatch.
std::string robust_csv(const OptimizeResult& r) {
  const RobustValidation& v = r.robust;
  std::string csv = "mismatch,start,nominal_best,robust_best\nnone," + format_number(v.start.nominal) + "," +
                    format_number(v.nominal.nominal) + "," + format_number(v.robust.nominal) + "\n";
  for (std::size_t k = 0; k < v.robust.per_mismatch.size(); ++k)
    csv += 'h' + std::to_string(k) + ',' + format_number(v.start.per_mismatch[k]) + ',' +
           format_number(v.nominal.per_mismatch[k]) + ',' + format_number(v.robust.per_mismatch[k]) + '\n';
  return csv;
}

/// "worst" or "0.9-quantile": the robust aggregate's name.
std::string quantile_name(double q) { return q == 1.0 ? "worst" : text_number(q, 4) + "-quantile"; }

/// A signed percentage: "+3.2 %", "-12 %", "+354 %" (whole from 10 % up), "n/a" where not finite.
std::string signed_percent(double p) {
  if (!std::isfinite(p)) return "n/a";
  const std::string digits = std::fabs(p) >= 10.0 ? text_number(std::round(p), 6) : text_number(p, 2);
  return (p >= 0.0 ? "+" : "") + digits + " %";
}

/// The relative change from `from` to `to` in percent, signed.
std::string percent(double from, double to) { return signed_percent(100.0 * (to - from) / std::fabs(from)); }

/// How long one robust evaluation took against one nominal one (both searches of the run).
double robust_cost_ratio(const OptimizeResult& r) {
  const auto& t = r.timing;
  if (t.evaluations == 0 || t.nominal_evaluations == 0 || t.nominal_evaluation_s <= 0.0) return 0.0;
  return (t.evaluation_s / static_cast<double>(t.evaluations)) /
         (t.nominal_evaluation_s / static_cast<double>(t.nominal_evaluations));
}

/// The throughput line's robust part: "; one robust evaluation took 8.1 times as long as a nominal one".
std::string robust_cost(const OptimizeResult& r) {
  if (!r.is_robust()) return "";
  return "; one robust evaluation (" + text::count(r.set.searched().size(), "flight") + ") took " +
         report_number(robust_cost_ratio(r), 3) + " times as long as a nominal one (" +
         text::count(r.set.flights.size(), "flight") + ")";
}

/// optimize.md's "Robustness": the mismatches, the table of the three points on the held-out
/// flights, and what robustness costs and buys.
std::string md_robust(const OptimizeResult& r) {
  const auto& o = r.options.robust;
  const RobustValidation& v = r.robust;
  const std::string q = quantile_name(o.quantile);
  const bool worst = o.quantile == 1.0;  // the quantile is the worst: one column
  std::string md = "## Robustness\n\nThe robust search minimised the " + q + " over " +
                   text::count(o.mismatches, "model mismatch", "model mismatches") +
                   " (seeds derive_seed(" + std::to_string(r.options.seed) + ", " + std::to_string(kMismatchOffset) +
                   " + k), mismatches.csv) of the objective of the set, every flight under every mismatch (" +
                   std::to_string(r.set.searched().size()) + " flights per evaluation), its constraints the worst "
                   "over all of them. The true vehicle is drawn around the one the controller believes (model.*): mass +-" +
                   report_number(100.0 * o.ranges.mass) + " %, each inertia +-" + report_number(100.0 * o.ranges.inertia) +
                   " %, vehicle.motor_tau in [" + report_number(o.ranges.tau_lo) + ", " + report_number(o.ranges.tau_hi) +
                   "] s" + (r.base.controller.plant == "rotors" ? "" : " (no effect on the ideal plant: it has no motors)") +
                   ". The nominal search ran first with the same options and budget (" +
                   text::count(r.nominal_history.size(), "evaluation") + ").\n\n"
                   "Held out: the " + text::count(r.set.held_out.size(), "held-out flight") + " without a mismatch "
                   "(nominal) and under " + std::to_string(v.robust.per_mismatch.size()) +
                   " held-out mismatches (seeds derive_seed(" + std::to_string(r.options.seed) + ", " +
                   std::to_string(kHeldOutMismatchOffset) + " + k), robust.csv).\n\n"
                   "| gains | nominal | " + (worst ? "" : q + " | ") + "worst | mismatched flights within limits |\n" +
                   (worst ? "|---|---|---|---|\n" : "|---|---|---|---|---|\n");
  const auto line = [&](const char* name, const RobustPoint& p) {
    return std::string("| ") + name + " | " + report_number(p.nominal) + " | " +
           (worst ? std::string() : report_number(p.quantile) + " | ") + report_number(p.worst) + " | " +
           std::to_string(p.within_limits) + "/" + std::to_string(p.n) + " |\n";
  };
  return md + line("start", v.start) + line("nominal optimum", v.nominal) + line("robust optimum", v.robust) +
         "\n**" + robust_line(r) + ".**\n\n";
}

std::string pareto_csv(const OptimizeResult& r) {
  std::string csv = "level,effort_bound,time,effort,objective,eval";
  for (const auto& v : r.variables) csv += "," + v.name;
  csv += "\n";
  for (const auto& p : r.pareto.points) {
    const Evaluation& e = r.history[p.row].e;
    csv += std::to_string(p.level) + "," + format_number(p.bound) + "," + format_number(e.time_agg) + "," + format_number(e.effort_agg) + "," +
           format_number(e.objective) + "," + std::to_string(r.history[p.row].index);
    for (const double x : e.x) field(csv, format_number(x));
    csv += "\n";
  }
  return csv;
}

/// How much higher the held-out objective is at the best point than at the start: "+62 %" (a
/// whole percent from 1 % up), or both values where the start's is 0.
std::string increase(const SetSummary& start, const SetSummary& best) {
  const double percent = 100.0 * (best.objective - start.objective) / std::fabs(start.objective);
  if (!std::isfinite(percent))
    return text_number(best.objective, 4) + " against " + text_number(start.objective, 4);
  return "+" + text_number(percent >= 1.0 ? std::round(percent) : percent, percent >= 1.0 ? 6 : 1) + " %";
}

/// optimize.md's first paragraph: the problem and the run.
std::string md_problem(const OptimizeResult& r) {
  const auto& o = r.options;
  const auto& sc = r.set.scenarios;
  const std::string random =
      r.set.random ? (sc.empty() ? "" : ", ") + std::to_string(r.set.random) + " random" : std::string();
  const std::string robust =
      r.is_robust() ? ", each under " + text::count(o.robust.mismatches, "model mismatch", "model mismatches") +
                          " in the robust search (" + text::count(r.set.searched().size(), "flight") + ")"
                    : std::string();
  return "Law " + r.base.controller.law + " on the " + r.base.controller.plant + " plant; " +
         text::count(r.set.flights.size(), "flight") + " per evaluation (" + text::join(sc) + random + ")" + robust +
         ". Objective: " + (r.is_robust() ? quantile_name(o.robust.quantile) + " over the mismatches of the " : "") +
         to_string(o.objective.aggregate) + " of " + report_number(o.objective.w_t) + " x " +
         to_string(o.objective.measure) + " + " + report_number(o.objective.w_e) + " x integrated effort. Algorithm " +
         o.search.algorithm + ", " + std::to_string(r.search_evaluations) + " evaluations (budget " +
         std::to_string(o.search.budget) + ", an upper bound: NLopt may stop earlier), seed " +
         std::to_string(o.seed) + ".\n\n";
}

/// optimize.md's tables of the variables and of the start and best points.
std::string md_points(const OptimizeResult& r) {
  const Evaluation& start = r.start();
  const Evaluation& best = r.best_evaluation();
  std::string md = std::string("Best point: evaluation ") + std::to_string(r.history[r.best].index) + ", " +
                   (best.feasible() ? "feasible" : "**infeasible** (no feasible point found)") + ".\n\n";
  const bool robust = r.is_robust();
  md += robust ? "| parameter | bounds | scale | start | nominal best | best (robust) |\n|---|---|---|---|---|---|\n"
               : "| parameter | bounds | scale | start | best |\n|---|---|---|---|---|\n";
  for (std::size_t j = 0; j < r.variables.size(); ++j) {
    const Variable& v = r.variables[j];
    md += "| " + v.name + " | [" + report_number(v.lo) + ", " + report_number(v.hi) + "] | " + (v.log ? "log" : "linear") + " | " +
          report_number(start.x[j]) + " | " +
          (robust ? report_number(r.nominal_history[r.nominal_best].e.x[j]) + " | " : std::string()) +
          report_number(best.x[j]) + " |\n";
  }
  md += "\n| point | objective | time term | effort term | settled | worst band violation (rad/s) | feasible |\n"
        "|---|---|---|---|---|---|---|\n";
  const auto line = [&](const char* name, const Evaluation& e) {
    return std::string("| ") + name + " | " + report_number(e.objective) + " | " + report_number(e.time_term) + " | " +
           report_number(e.effort_term) + " | " + std::to_string(e.settled) + "/" + std::to_string(e.flights.size()) + " | " +
           report_number(e.c[0]) + " | " + (e.feasible() ? "yes" : "no") + " |\n";
  };
  return md + line("start", start) + line("best", best) + "\n";
}

/// A weight of an eigenvector, signed: "+0.71", "-0.05".
std::string weight_text(double w) { return (w >= 0.0 ? "+" : "") + text_number(w, 2); }

/// An eigenvector as its weights of magnitude 0.05 or more, largest first: "+0.71 gains.C1, +0.7
/// gains.mu".
std::string direction_text(const OptimizeResult& r, const Eigen::VectorXd& v) {
  std::vector<std::size_t> order(r.variables.size());
  for (std::size_t j = 0; j < order.size(); ++j) order[j] = j;
  const auto w = [&](std::size_t j) { return v(static_cast<Eigen::Index>(j)); };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return std::fabs(w(a)) > std::fabs(w(b)); });
  std::vector<std::string> parts;
  for (const std::size_t j : order)
    if (std::fabs(w(j)) >= 0.05) parts.push_back(weight_text(w(j)) + " " + r.variables[j].name);
  return text::join(parts);
}

/// The index of the eigenvalue of least magnitude (the first of equal ones).
Eigen::Index flattest(const Sensitivities& s) {
  Eigen::Index f = 0;
  for (Eigen::Index i = 1; i < s.eigenvalues.size(); ++i)
    if (std::fabs(s.eigenvalues(i)) < std::fabs(s.eigenvalues(f))) f = i;
  return f;
}

/// For each variable at a bound of its box (within 0.1 % of the unit interval), whether the
/// objective falls or rises beyond it: the one-sided slope on the side outside the box.
std::string md_bounds(const OptimizeResult& r) {
  const Sensitivities& s = r.sensitivities.s;
  std::string md;
  for (std::size_t j = 0; j < r.variables.size(); ++j) {
    const Variable& var = r.variables[j];
    if (var.hi == var.lo) continue;
    const double u = var.to_unit(r.best_evaluation().x[j]);
    const bool upper = u >= 1.0 - 1e-3, lower = u <= 1e-3;
    if (!upper && !lower) continue;
    const auto i = static_cast<Eigen::Index>(j);
    const double slope = upper ? s.forward_rel(i) : s.backward_rel(i);
    const bool falls = upper ? slope < 0.0 : slope > 0.0;  // J lower on the probe outside the box
    md += " " + var.name + " is at its " + (upper ? "upper" : "lower") + " bound, and the objective " +
          (falls ? "still falls" : "does not fall") + " beyond it (" + (upper ? "forward" : "backward") +
          " slope " + report_number(slope) + ")" +
          (falls ? ": a wider bound may lower it." : ": the bound does not hold the search back.");
  }
  return md;
}

/// The sentences about the directions: the flattest (with the change of J a step of 0.1 along it
/// predicts), the largest gradient and the stiffest direction, a negative eigenvalue, and the
/// variables at a bound (md_bounds).
std::string md_directions(const OptimizeResult& r) {
  const Sensitivities& s = r.sensitivities.s;
  const Eigen::Index f = flattest(s);
  const Eigen::VectorXd v = s.eigenvectors.col(f);
  const double t = 0.1, change = 100.0 * (s.gradient_rel.dot(v) * t + 0.5 * s.eigenvalues(f) * t * t);
  std::string md = "The flattest direction is " + direction_text(r, v) + " (eigenvalue " +
                   report_number(s.eigenvalues(f)) + "): a step of 0.1 along it (about 10 % in the log-scaled "
                   "variables) changes the objective by about " + report_number(change, 2) + " %.";
  Eigen::Index steep = 0;
  s.gradient_rel.cwiseAbs().maxCoeff(&steep);
  const Eigen::Index stiff = s.eigenvalues.size() - 1;
  md += " The largest gradient is that of " + r.variables[static_cast<std::size_t>(steep)].name + " (g = " +
        report_number(s.gradient_rel(steep)) + "); the stiffest direction is " +
        direction_text(r, s.eigenvectors.col(stiff)) + " (eigenvalue " + report_number(s.eigenvalues(stiff)) +
        ").";
  // A negative eigenvalue that is not round-off or noise against the largest one.
  if (s.eigenvalues(0) < -0.01 * s.eigenvalues.cwiseAbs().maxCoeff())
    md += " H has a negative eigenvalue (" + report_number(s.eigenvalues(0)) + ", " +
          direction_text(r, s.eigenvectors.col(0)) + "): the best point is not a local minimum of the "
          "objective along it (a constraint or the end of the search holds it there).";
  return md + md_bounds(r) + "\n\n";
}

/// The variables whose one-sided slopes have opposite signs, ", "-separated.
std::string turning_variables(const OptimizeResult& r) {
  const Sensitivities& s = r.sensitivities.s;
  std::vector<std::string> names;
  for (std::size_t j = 0; j < r.variables.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    if (s.forward_rel(i) * s.backward_rel(i) < 0.0) names.push_back(r.variables[j].name);
  }
  return text::join(names);
}

/// The paragraph above the tables: what was computed, how, at what cost, what "normalised" means.
std::string md_sensitivity_method(const OptimizeResult& r) {
  const ObjectiveSensitivities& z = r.sensitivities;
  const std::size_t n = z.s.evaluations;
  std::string md =
      "Central finite differences of the objective J = " + report_number(z.s.f0) + " around the best point, on the "
      "search's flights (the same flights and seeds), with a step h = " + report_number(z.step) +
      " in each variable's coordinate z: ln p for a log-scaled variable (p times e^(+-h)), p / range for a linear "
      "one; " + std::to_string(n) + " evaluations (2 n^2 + 1), not in history.csv. Normalised: g = (1/J) dJ/dz and "
      "H = (1/J) d2J/dz dz, so that for a log-scaled variable a 1 % change changes J by about g %. The backward "
      "and forward slopes are the one-sided differences (1/J) (J(z) - J(z - h)) / h and (1/J) (J(z + h) - J(z)) / h. "
      "The constraints do not enter: " + std::to_string(z.infeasible_probes) + " of the " + std::to_string(n) +
      " probes violate one; " + std::to_string(z.outside_box) + " lie outside the search box (flown all the same: "
      "the box is the search's choice, not a physical limit).";
  if (r.options.objective.measure == TimeMeasure::settling)
    md += " The settling time makes J piecewise constant in the gains (it jumps where a flight leaves or enters "
          "the arrival tolerance): these differences measure its jumps over the step as much as its slope "
          "(--time-measure itae is smoother).";
  return md + "\n\n";
}

/// optimize.md's "Sensitivities at the best point" (sensitivity.hpp), or why they are missing.
std::string md_sensitivities(const OptimizeResult& r) {
  const ObjectiveSensitivities& z = r.sensitivities;
  std::string md = "## Sensitivities at the best point\n\n";
  if (!z.computed) {
    std::string why = z.reason;
    if (!why.empty()) why[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(why[0])));
    return md + why + ".\n\n";
  }
  const Sensitivities& s = z.s;
  md += md_sensitivity_method(r) +
        "| variable | coordinate | best | g | backward slope | forward slope | H (diagonal) |\n"
        "|---|---|---|---|---|---|---|\n";
  for (std::size_t j = 0; j < r.variables.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    md += "| " + r.variables[j].name + " | " + coordinate_name(r.variables[j]) + " | " +
          report_number(r.best_evaluation().x[j]) + " | " + report_number(s.gradient_rel(i)) + " | " +
          report_number(s.backward_rel(i)) + " | " + report_number(s.forward_rel(i)) + " | " +
          report_number(s.hessian_rel(i, i)) + " |\n";
  }
  md += "\nThe eigenvalues of H, ascending, with their unit eigenvectors (weights of 0.05 or more, largest "
        "first):\n\n| eigenvalue | eigenvector |\n|---|---|\n";
  for (Eigen::Index i = 0; i < s.eigenvalues.size(); ++i)
    md += "| " + report_number(s.eigenvalues(i)) + " | " + direction_text(r, s.eigenvectors.col(i)) + " |\n";
  md += "\n" + md_directions(r);
  const std::string turning = turning_variables(r);
  if (!turning.empty())
    md += "The one-sided slopes have opposite signs along " + turning + ": J turns within the step there (a "
          "minimum, or a kink where a flight's settling time or an event jumps). A curvature keeps H when the step "
          "changes (--sensitivity-step), a kink makes it grow as 1/h.\n\n";
  return md;
}

std::string optimize_md(const OptimizeResult& r) {
  const std::string warning = held_out_warning(r);
  std::string md = "# varp optimize\n\n**Result:** " + result_line(r) + ".\n\n" +
                   (warning.empty() ? "" : "**Warning:** " + warning + ".\n\n") +
                   (r.robust.computed() ? "**Robust:** " + robust_line(r) + ".\n\n" : "") + md_problem(r) + md_points(r);
  if (!r.set.held_out.empty()) md += "## Validation\n\n" + validation_md(r) + "\n";
  if (r.robust.computed()) md += md_robust(r);
  if (r.options.pareto.levels > 0)
    md += "## Pareto front\n\n" + std::to_string(r.pareto.points.size()) + " of " +
          std::to_string(r.options.pareto.levels) + " effort levels have a feasible point (pareto.csv).\n\n";
  md += md_floor(r);
  md += md_sensitivities(r);
  md += "Throughput: " + report_number(r.timing.evaluations_per_s()) + " evaluations per second (" +
        text::count(r.set.searched().size(), "flight") + " each, --jobs " + std::to_string(r.timing.jobs) + ", " +
        text::count(r.timing.ranks, "rank") + ")" + robust_cost(r) + ".\n";
  return md;
}

void json_points(JsonWriter& j, const OptimizeResult& r) {
  const Evaluation& start = r.start();
  const Evaluation& best = r.best_evaluation();
  j.key("feasible").value(best.feasible()).key("best_eval").value(r.history[r.best].index);
  j.key("start_objective").value(start.objective).key("best_objective").value(best.objective);
  j.key("start_feasible").value(start.feasible());
  j.key("start_time_term").value(start.time_term).key("best_time_term").value(best.time_term);
  j.key("start_effort_term").value(start.effort_term).key("best_effort_term").value(best.effort_term);
  j.key("best").begin_object();
  for (std::size_t k = 0; k < r.variables.size(); ++k) j.key(r.variables[k].name).value(best.x[k]);
  j.end_object();
  j.key("constraints").begin_object();
  for (std::size_t k = 0; k < best.c.size(); ++k) j.key(r.constraint_names[k]).value(best.c[k]);
  j.end_object();
}

/// summary.json's "sensitivities": normalised (sensitivity.hpp); the Hessian's rows and columns and
/// each eigenvector in the order of "coordinates".
void json_sensitivities(JsonWriter& j, const OptimizeResult& r) {
  const ObjectiveSensitivities& z = r.sensitivities;
  j.key("sensitivities").begin_object();
  j.key("computed").value(z.computed);
  if (!z.computed) {
    j.key("reason").value(z.reason).end_object();
    return;
  }
  const Sensitivities& s = z.s;
  j.key("step").value(z.step).key("evaluations").value(s.evaluations).key("objective").value(s.f0);
  j.key("infeasible_probes").value(z.infeasible_probes).key("probes_outside_box").value(z.outside_box);
  j.key("coordinates").begin_object();
  for (const auto& v : r.variables) j.key(v.name).value(coordinate_name(v));
  j.end_object();
  const auto by_name = [&](const char* key, const Eigen::VectorXd& x) {
    j.key(key).begin_object();
    for (std::size_t k = 0; k < r.variables.size(); ++k)
      j.key(r.variables[k].name).value(x(static_cast<Eigen::Index>(k)));
    j.end_object();
  };
  by_name("gradient", s.gradient_rel);
  by_name("backward_slope", s.backward_rel);
  by_name("forward_slope", s.forward_rel);
  j.key("hessian").begin_array();
  for (Eigen::Index i = 0; i < s.hessian_rel.rows(); ++i) {
    const Eigen::VectorXd row = s.hessian_rel.row(i);
    j.numbers(row.data(), static_cast<std::size_t>(row.size()));
  }
  j.end_array();
  j.key("eigenvalues").numbers(s.eigenvalues.data(), static_cast<std::size_t>(s.eigenvalues.size()));
  j.key("eigenvectors").begin_array();
  for (Eigen::Index i = 0; i < s.eigenvectors.cols(); ++i) {
    j.begin_object();
    for (std::size_t k = 0; k < r.variables.size(); ++k)
      j.key(r.variables[k].name).value(s.eigenvectors(static_cast<Eigen::Index>(k), i));
    j.end_object();
  }
  j.end_array();
  j.key("flattest").value(static_cast<std::size_t>(flattest(s)));
  j.end_object();
}

/// summary.json's "robust": the set and the three points on the held-out flights.
void json_robust(JsonWriter& j, const OptimizeResult& r) {
  const RobustValidation& v = r.robust;
  j.key("robust").begin_object();
  j.key("mismatches").value(r.options.robust.mismatches).key("quantile").value(r.options.robust.quantile);
  j.key("flights_per_evaluation").value(r.set.searched().size());
  j.key("held_out_mismatches").value(v.robust.per_mismatch.size()).key("held_out_flights").value(r.set.held_out.size());
  j.key("nominal_evaluations").value(r.nominal_history.size());
  j.key("nominal_best_eval").value(r.nominal_history[r.nominal_best].index);
  const auto point = [&](const char* name, const RobustPoint& p) {
    j.key(name).begin_object();
    j.key("nominal").value(p.nominal).key("quantile").value(p.quantile).key("worst").value(p.worst);
    j.key("within_limits").value(p.within_limits).key("flights").value(p.n);
    j.end_object();
  };
  point("start", v.start);
  point("nominal_best", v.nominal);
  point("robust_best", v.robust);
  j.key("nominal_best_values").begin_object();
  for (std::size_t k = 0; k < r.variables.size(); ++k) j.key(r.variables[k].name).value(v.nominal.x[k]);
  j.end_object();
  j.key("cost_of_robustness_percent").value(100.0 * (v.robust.nominal - v.nominal.nominal) / std::fabs(v.nominal.nominal));
  j.key("quantile_bought_percent").value(100.0 * (v.nominal.quantile - v.robust.quantile) / std::fabs(v.nominal.quantile));
  j.end_object();
}

void json_validation_and_timing(JsonWriter& j, const OptimizeResult& r) {
  if (!r.set.held_out.empty()) {
    const SetSummary& vs = r.validation.start_summary;
    const SetSummary& vb = r.validation.best_summary;
    j.key("validation").begin_object();
    j.key("flights").value(r.set.held_out.size());
    j.key("start_objective").value(vs.objective).key("best_objective").value(vb.objective);
    j.key("start_settled").value(vs.settled).key("best_settled").value(vb.settled);
    j.end_object();
  }
  if (r.options.pareto.levels > 0) {
    j.key("pareto_points").value(r.pareto.points.size());
    j.key("pareto_levels_without_feasible").value(r.pareto.missing);
  }
  if (r.robust.computed()) json_robust(j, r);
  // Measurements (machine-dependent; not part of the reproducible results).
  j.key("timing").begin_object();
  j.key("wall_s").value(r.timing.wall_s).key("evaluation_s").value(r.timing.evaluation_s);
  j.key("evaluations_per_s").value(r.timing.evaluations_per_s()).key("jobs").value(r.timing.jobs);
  j.key("ranks").value(r.timing.ranks);
  if (r.is_robust())
    j.key("nominal_evaluation_s").value(r.timing.nominal_evaluation_s).key("robust_to_nominal_evaluation_time")
        .value(robust_cost_ratio(r));
  j.end_object();
}

std::string summary_json(const OptimizeResult& r) {
  JsonWriter j;
  j.begin_object();
  j.key("algorithm").value(r.options.search.algorithm).key("budget").value(r.options.search.budget);
  j.key("seed").value(r.options.seed);
  j.key("evaluations").value(r.search_evaluations).key("evaluations_total").value(r.history.size());
  j.key("flights").value(r.set.flights.size());
  j.key("nlopt_results").begin_object();
  for (const auto& p : r.nlopt_results) j.key(p.phase).value(p.result);
  j.end_object();
  json_points(j, r);
  json_floor(j, r);
  json_sensitivities(j, r);
  json_validation_and_timing(j, r);
  j.end_object();
  return j.str();
}

}  // namespace

std::string result_line(const OptimizeResult& r) {
  const Evaluation& start = r.start();
  const Evaluation& best = r.best_evaluation();
  std::string line = "objective " + text_number(start.objective, 4) + " -> " + text_number(best.objective, 4) +
                     " in-sample (" + text::count(r.set.searched().size(), "flight") + ", " +
                     (best.feasible() ? "feasible" : "infeasible") + "); ";
  if (r.set.held_out.empty()) return line + "no held-out flights (--validate 0)";
  const SetSummary& vs = r.validation.start_summary;
  const SetSummary& vb = r.validation.best_summary;
  return line + "held-out " + text_number(vs.objective, 4) + " -> " + text_number(vb.objective, 4) + " (" +
         text::count(r.set.held_out.size(), "random flight") + " of " + r.set.random_scenario + ", " +
         std::to_string(vs.within_limits) + " -> " + std::to_string(vb.within_limits) + " within the limits)";
}

std::string robust_line(const OptimizeResult& r) {
  const RobustValidation& v = r.robust;
  if (!v.computed()) return "";
  const std::string q = quantile_name(r.options.robust.quantile);
  // A reduction of the quantile is what robustness buys: percent() of the values in reverse order
  // would be relative to the other one.
  return "robustness costs " + percent(v.nominal.nominal, v.robust.nominal) + " of the nominal objective (" +
         text_number(v.nominal.nominal, 4) + " -> " + text_number(v.robust.nominal, 4) + ") and buys " +
         signed_percent(100.0 * (v.nominal.quantile - v.robust.quantile) / std::fabs(v.nominal.quantile)) +
         " of the " + q + " (" + text_number(v.nominal.quantile, 4) + " -> " +
         text_number(v.robust.quantile, 4) + "), nominal optimum -> robust optimum on " +
         text::count(v.robust.per_mismatch.size(), "held-out mismatch", "held-out mismatches");
}

namespace {

/// held_out_warning of a robust run: what it minimised, the quantile over the held-out mismatches.
std::string robust_held_out_warning(const OptimizeResult& r) {
  const RobustPoint& s = r.robust.start;
  const RobustPoint& b = r.robust.robust;
  const bool worse = b.quantile > s.quantile, fewer = b.within_limits < s.within_limits;
  if (!worse && !fewer) return "";
  const std::string q = quantile_name(r.options.robust.quantile);
  std::string how = worse ? "has a higher " + q + " on the held-out mismatches than the start (" +
                                percent(s.quantile, b.quantile) + ")"
                          : "";
  if (fewer)
    how += std::string(worse ? " and keeps" : "keeps") + " fewer mismatched held-out flights within the limits (" +
           std::to_string(b.within_limits) + " of " + std::to_string(b.n) + ", the start " +
           std::to_string(s.within_limits) + ")";
  return "the robust optimum " + how + ": its mismatches do not represent the held-out ones; use more (--robust K)";
}

}  // namespace

std::string held_out_warning(const OptimizeResult& r) {
  if (r.robust.computed()) return robust_held_out_warning(r);
  if (r.set.held_out.empty()) return "";
  const SetSummary& vs = r.validation.start_summary;
  const SetSummary& vb = r.validation.best_summary;
  const bool worse = vb.objective > vs.objective, fewer = vb.within_limits < vs.within_limits;
  if (!worse && !fewer) return "";
  std::string how = worse ? "is WORSE on the held-out flights (" + increase(vs, vb) + ")" : "";
  if (fewer)
    how += std::string(worse ? " and keeps fewer of them" : "keeps fewer held-out flights") +
           " within the limits (" + std::to_string(vb.within_limits) + " of " + std::to_string(vb.n) +
           ", the start " + std::to_string(vs.within_limits) + ")";
  return "the best point " + how +
         ": it fits the search's flights only; search over more scenarios (--scenarios S,... or all) or "
         "add random flights (--random N)";
}

std::vector<std::string> optimize_files(const OptimizeResult& r) {
  std::vector<std::string> files{"history.csv", "best.ini", "best_config.ini", "best_flights.csv", "optimize.md",
                                 "summary.json"};
  if (!r.set.held_out.empty()) files.insert(files.end(), {"validation.csv", "validation.md"});
  if (r.options.pareto.levels > 0) files.push_back("pareto.csv");
  if (r.robust.computed()) files.insert(files.end(), {"mismatches.csv", "robust.csv"});
  files.insert(files.end(), {"config.ini", "manifest.json"});
  return files;
}

std::filesystem::path write_optimize(const OptimizeResult& r, const engine::RunRecord& run,
                                     const std::filesystem::path& out) {
  OutputDir dir(out);
  write_file_atomic(dir.path() / "history.csv", history_csv(r));
  write_file_atomic(dir.path() / "best.ini", best_ini(r));
  write_file_atomic(dir.path() / "best_config.ini", best_config_ini(r));
  write_file_atomic(dir.path() / "best_flights.csv", best_flights_csv(r));
  if (!r.set.held_out.empty()) {
    write_file_atomic(dir.path() / "validation.csv", validation_csv(r));
    write_file_atomic(dir.path() / "validation.md", validation_md(r));
  }
  if (r.options.pareto.levels > 0) write_file_atomic(dir.path() / "pareto.csv", pareto_csv(r));
  if (r.robust.computed()) {
    write_file_atomic(dir.path() / "mismatches.csv", mismatches_csv(r));
    write_file_atomic(dir.path() / "robust.csv", robust_csv(r));
  }
  write_file_atomic(dir.path() / "optimize.md", optimize_md(r));
  write_file_atomic(dir.path() / "summary.json", summary_json(r));
  engine::write_run_files(dir.path(), run, r.base, optimize_files(r));
  dir.commit();
  return dir.final_path();
}

}  // namespace varp::studies
