// plan_sweep, run_sweep and the rows of the sweep (sweep.hpp).
#include <algorithm>
#include <array>
#include <charconv>
#include <stdexcept>
#include <utility>

#include "varp/sim/flight.hpp"
#include "varp/sim/ini.hpp"
#include "varp/sim/number_text.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/sweep/sweep.hpp"

namespace varp::studies {

namespace {

constexpr std::array<FlightStatus, 4> kStatuses{
    FlightStatus::ok, FlightStatus::diverged, FlightStatus::undefined_state, FlightStatus::integrator_failure};

[[noreturn]] void malformed(std::string_view text) {
  throw std::runtime_error("sweep: malformed point row '" + std::string(text) + "'");
}

/// A number as format_number wrote it (shortest round trip, "inf", "nan"), the whole text.
double number(std::string_view s, std::string_view row) {
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) malformed(row);
  return x;
}

std::size_t count(std::string_view s, std::string_view row) {
  std::size_t n = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
  if (s.empty() || ec != std::errc() || ptr != s.data() + s.size()) malformed(row);
  return n;
}

FlightStatus status_of(const std::string& s, std::string_view row) {
  for (const FlightStatus st : flight_statuses())
    if (s == to_string(st)) return st;
  malformed(row);
}

/// The swept parameters in table order: validate(point) checks their rows in that order.
std::vector<const ParamSpec*> in_table_order(const std::vector<const ParamSpec*>& swept) {
  std::vector<const ParamSpec*> out;
  for (const auto& p : param_table())
    if (std::find(swept.begin(), swept.end(), &p) != swept.end()) out.push_back(&p);
  return out;
}

/// validate(c) for a point of a valid base: only the rows of the swept parameters can fail (each
/// row checks its own value), then the cross checks.
void check_point(const Config& c, const std::vector<const ParamSpec*>& swept_in_table_order) {
  for (const auto* p : swept_in_table_order)
    if (p->check) p->check(c);
  for (const auto& x : cross_checks()) x.check(c);
}

void tally(SweepResult& r) {
  for (const FlightStatus st : kStatuses) r.by_status[to_string(st)] = 0;
  r.missing.assign(r.plan.options.responses.size(), 0);
  for (const auto& p : r.points) {
    ++r.by_status[to_string(p.status)];
    r.successes += p.success;
    for (std::size_t i = 0; i < p.responses.size(); ++i) r.missing[i] += !p.responses[i].has_value();
  }
}

}  // namespace

Config SweepPlan::point_config(std::size_t k) const {
  Config c = base;
  for (std::size_t i = 0; i < design.params.size(); ++i) *design.params[i]->number(c) = design.points[k][i];
  return c;
}

SweepPlan plan_sweep(const SweepOptions& o, const Config& base) {
  check_sweep_method(o.method);
  check_sweep_responses(o.responses);  // before the design, as the command line reports them
  return plan_sweep(o, make_sweep_design(o), base);
}

SweepPlan plan_sweep(const SweepOptions& o, SweepDesign design, const Config& base) {
  check_sweep_responses(o.responses);
  if (design.points.empty()) throw ConfigError("sweep: the design has no points");
  for (const auto& pt : design.points)
    if (pt.size() != design.params.size()) throw ConfigError("sweep: a point without one value per parameter");
  SweepPlan plan{o, std::move(design), base};
  // Every point must be a valid configuration: refused now rather than failing mid-study.
  const auto swept = in_table_order(plan.design.params);
  bool all_trivial = true;
  for (std::size_t k = 0; k < plan.design.points.size(); ++k) {
    const Config c = plan.point_config(k);
    try {
      check_point(c, swept);
    } catch (const ConfigError& e) {
      throw ConfigError("sweep point " + std::to_string(k) + " (" + sweep_point_text(plan.design, k) +
                        "): " + e.what());
    }
    all_trivial = all_trivial && !trivial_flight_reason(c).empty();
  }
  if (all_trivial)
    throw ConfigError("every sweep point measures nothing: " + trivial_flight_reason(plan.point_config(0)));
  return plan;
}

SweepPoint SweepPoint::of(std::size_t index, const std::vector<double>& values, const Summary& s,
                          const std::vector<std::string>& responses) {
  SweepPoint p;
  p.index = index;
  p.values = values;
  p.status = s.status;
  for (const auto& name : responses) p.responses.push_back(summary_metric(s, name));
  p.success = succeeded(s, Success::met_target);
  return p;
}

std::string SweepPoint::csv_row() const {
  std::string r = std::to_string(index);
  for (const double x : values) r += ',' + format_number(x);
  r += ',';
  r += to_string(status);
  for (const auto& v : responses) r += ',' + (v ? format_number(*v) : std::string());
  return r;
}

std::string SweepPoint::to_text() const {
  return csv_row() + ';' + std::to_string(values.size()) + ';' + (success ? '1' : '0');
}

SweepPoint SweepPoint::from_text(std::string_view text) {
  const std::size_t b = text.rfind(';');
  const std::size_t npos = std::string_view::npos;
  const std::size_t a = b == npos || b == 0 ? npos : text.rfind(';', b - 1);
  if (a == npos) malformed(text);
  const std::size_t nvalues = count(text.substr(a + 1, b - a - 1), text);
  const std::string_view flag = text.substr(b + 1);
  const auto f = text::split_fields(text.substr(0, a), ',');
  if (nvalues > f.size() || f.size() - nvalues < 2 || (flag != "0" && flag != "1")) malformed(text);
  SweepPoint p;
  p.index = count(f[0], text);
  for (std::size_t i = 1; i <= nvalues; ++i) p.values.push_back(number(f[i], text));
  p.status = status_of(f[nvalues + 1], text);
  for (std::size_t i = nvalues + 2; i < f.size(); ++i)
    p.responses.push_back(f[i].empty() ? std::nullopt : std::optional<double>(number(f[i], text)));
  p.success = flag == "1";
  return p;
}

std::string sweep_header(const SweepPlan& plan) {
  std::string h = "index";
  for (const auto* p : plan.design.params) h += "," + p->name;
  h += ",status";
  for (const auto& r : plan.options.responses) h += "," + r;
  return h;
}

std::string sweep_fingerprint(const SweepPlan& plan) {
  // Version 2: the logged rows carry the success of each point after the sweep.csv row.
  std::string names;
  for (const auto* p : plan.design.params) names += (names.empty() ? "" : ", ") + p->name;
  std::string fp = "varp sweep 2\nmethod = " + plan.options.method + "\nresponses = " +
                   text::join(plan.options.responses) + "\nparameters = " + names + "\npoints:\n";
  for (std::size_t k = 0; k < plan.design.points.size(); ++k) fp += sweep_point_text(plan.design, k) + "\n";
  return fp + to_ini(plan.base);
}

SweepResult run_sweep(const SweepPlan& plan, engine::Context& ctx) {
  SweepResult r;
  r.plan = plan;
  ctx.begin("sweep", sweep_fingerprint(plan));
  r.points = ctx.map<SweepPoint>("points", plan.design.points.size(), [&](std::size_t k) {
    return SweepPoint::of(k, plan.design.points[k], run_flight(plan.point_config(k)), plan.options.responses);
  });
  tally(r);
  r.evaluated = ctx.evaluated();
  r.resumed = ctx.resumed();
  return r;
}

SweepResult run_sweep(const SweepOptions& o, const Config& base, engine::Context& ctx) {
  return run_sweep(plan_sweep(o, base), ctx);
}

}  // namespace varp::studies
