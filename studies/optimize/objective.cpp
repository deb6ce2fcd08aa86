// The objective and the constraints (objective.hpp).
#include "varp/studies/optimize/objective.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "varp/sim/number_text.hpp"
#include "varp/sim/text.hpp"

namespace varp::studies {

namespace {

double number_of(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0')
    throw std::runtime_error("optimize: malformed number '" + s + "' in a flight row");
  return v;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

const char* to_string(Aggregate a) { return a == Aggregate::worst ? "worst" : "mean"; }
const char* to_string(TimeMeasure m) { return m == TimeMeasure::itae ? "itae" : "settling"; }

FlightResult FlightResult::of(const Summary& s, const Config& c, const ObjectiveSpec& o) {
  FlightResult r;
  r.status = s.status;
  r.met = succeeded(s, Success::met_target);
  r.time_to_target = s.time_to_target;
  const bool ok = s.status == FlightStatus::ok;
  const double tf = c.sim.tf;
  if (o.measure == TimeMeasure::itae) {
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
  if (s.min_clearance) r.clearance = s.min_clearance->m;
  return r;
}

bool FlightResult::within_limits(const ObjectiveSpec& o) const {
  return band <= 0.0 && min_w2 >= 0.0 && min_r33 > 0.0 && status == FlightStatus::ok &&
         (!o.max_tilt || max_tilt <= *o.max_tilt) &&
         (!o.min_clearance || !clearance || *clearance >= *o.min_clearance);  // no obstacles: no constraint
}

std::string FlightResult::to_text() const {
  return std::string(varp::to_string(status)) + ' ' + (met ? "1 " : "0 ") + format_number(time) + ' ' + format_number(effort) + ' ' +
         format_number(band) + ' ' + format_number(min_w2) + ' ' + format_number(min_r33) + ' ' + format_number(max_tilt) + ' ' +
         (time_to_target ? format_number(*time_to_target) : std::string("-")) + ' ' +
         (clearance ? format_number(*clearance) : std::string("-"));
}

FlightResult FlightResult::from_text(std::string_view text) {
  const std::vector<std::string> f = text::split_fields(text, ' ');
  if (f.size() != 10) throw std::runtime_error("optimize: malformed flight row '" + std::string(text) + "'");
  FlightResult r;
  r.status = parse_flight_status(f[0], "optimize");
  r.met = f[1] == "1";
  r.time = number_of(f[2]);
  r.effort = number_of(f[3]);
  r.band = number_of(f[4]);
  r.min_w2 = number_of(f[5]);
  r.min_r33 = number_of(f[6]);
  r.max_tilt = number_of(f[7]);
  if (f[8] != "-") r.time_to_target = number_of(f[8]);
  if (f[9] != "-") r.clearance = number_of(f[9]);
  return r;
}

double nlopt_value(double v) {
  if (std::isfinite(v)) return v;
  return v == -kInf ? -kBadConstraint : kBadConstraint;
}

bool Evaluation::feasible() const {
  return std::all_of(c.begin(), c.end(), [](double v) { return v <= 0.0; });
}

double Evaluation::violation() const {
  double m = 0.0;
  for (const double v : c) m = std::max(m, nlopt_value(v));
  return m;
}

std::vector<std::string> constraint_names(const ObjectiveSpec& o, bool pareto) {
  std::vector<std::string> n{"c_band", "c_w2", "c_r33", "c_stopped"};
  if (o.max_tilt) n.push_back("c_tilt");
  if (o.min_clearance) n.push_back("c_clearance");
  if (pareto) n.push_back("c_effort");
  return n;
}

namespace {

/// The aggregated time and effort: the mean over the flights, or the flight with the largest
/// objective (the first of equal ones).
void aggregate_terms(Evaluation& e, const ObjectiveSpec& o) {
  if (o.aggregate == Aggregate::worst && !e.flights.empty()) {
    std::size_t worst = 0;
    for (std::size_t i = 0; i < e.flights.size(); ++i)
      if (e.flights[i].objective(o) > e.flights[worst].objective(o)) worst = i;
    e.time_agg = e.flights[worst].time;
    e.effort_agg = e.flights[worst].effort;
  } else {
    const double n = static_cast<double>(e.flights.size());
    for (const auto& f : e.flights) {
      e.time_agg += f.time / n;
      e.effort_agg += f.effort / n;
    }
  }
  e.time_term = o.w_t * e.time_agg;
  e.effort_term = o.w_e * e.effort_agg;
  e.objective = e.time_term + e.effort_term;
}

}  // namespace

Evaluation aggregate(std::vector<double> x, std::vector<FlightResult> flights, const ObjectiveSpec& o,
                     double w_min, std::optional<double> effort_bound) {
  Evaluation e;
  e.x = std::move(x);
  e.flights = std::move(flights);
  double band = -kInf, min_w2 = kInf, min_r33 = kInf, tilt = 0.0, stopped = 0.0, clear = kInf;
  for (const FlightResult& f : e.flights) {
    e.settled += f.met;
    band = std::max(band, f.band);
    min_w2 = std::min(min_w2, f.min_w2);
    min_r33 = std::min(min_r33, f.min_r33);
    tilt = std::max(tilt, f.max_tilt);
    stopped += f.status != FlightStatus::ok;
    if (f.clearance) clear = std::min(clear, *f.clearance);
  }
  aggregate_terms(e, o);
  e.c = {band, -min_w2 / (w_min * w_min), -min_r33, stopped};
  if (o.max_tilt) e.c.push_back(tilt - *o.max_tilt);
  if (o.min_clearance) e.c.push_back(*o.min_clearance - clear);  // -inf without obstacles: satisfied
  if (effort_bound) e.c.push_back(e.effort_agg - *effort_bound);
  return e;
}

void check_objective(const ObjectiveSpec& o) {
  if (!(o.w_t >= 0.0) || !std::isfinite(o.w_t)) throw ConfigError("--w-time: must be finite and >= 0");
  if (!(o.w_e >= 0.0) || !std::isfinite(o.w_e)) throw ConfigError("--w-effort: must be finite and >= 0");
  if (o.w_t == 0.0 && o.w_e == 0.0) throw ConfigError("--w-time, --w-effort: both weights are 0");
  if (o.max_tilt && !(*o.max_tilt > 0.0 && *o.max_tilt < 180.0))
    throw ConfigError("--max-tilt: must be in (0, 180) degrees");
  if (o.min_clearance && !std::isfinite(*o.min_clearance))
    throw ConfigError("--min-clearance: must be a finite distance (m)");
}

SetSummary summarise(const std::vector<FlightResult>& flights, const ObjectiveSpec& o, double w_min) {
  const Evaluation e = aggregate({}, flights, o, w_min);
  SetSummary s{e.objective, e.time_agg, e.effort_agg, e.c[0], e.settled, 0, flights.size(), std::nullopt, 0};
  for (const auto& f : flights) {
    s.within_limits += f.within_limits(o);
    s.collisions += f.status == FlightStatus::collision;
    if (f.clearance && (!s.min_clearance || *f.clearance < *s.min_clearance)) s.min_clearance = f.clearance;
  }
  return s;
}

}  // namespace varp::studies
