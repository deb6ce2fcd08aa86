// The rows of a comparison (compare.csv) and their per-law aggregation (compare.hpp).
#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "varp/sim/number_text.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/compare/compare.hpp"

namespace varp::studies {

namespace {

const std::vector<std::string>& columns() {
  static const std::vector<std::string> c{
      "law", "flight", "scenario", "seed", "status", "success", "met_target", "time_to_target",
      "final_distance", "peak_effort", "integrated_effort", "max_tilt_deg", "saturation_time",
      "saturation_time_1", "saturation_time_2", "saturation_time_3", "saturation_time_4",
      "max_torque_error", "max_thrust_error", "realizable", "t_end", "min_clearance", "reason"};
  return c;
}

/// The fields of a compare.csv row: `reason`, the last one, may hold commas (CSV-quoted).
std::vector<std::string> split_row(std::string_view row) {
  const std::size_t n = columns().size();
  std::vector<std::string> f;
  std::size_t pos = 0;
  while (f.size() + 1 < n) {
    const std::size_t c = row.find(',', pos);
    if (c == std::string_view::npos)
      throw std::runtime_error("compare: malformed row '" + std::string(row) + "'");
    f.emplace_back(row.substr(pos, c - pos));
    pos = c + 1;
  }
  f.emplace_back(row.substr(pos));
  return f;
}

std::optional<double> optional_number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  return std::strtod(s.c_str(), nullptr);
}

double number(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

std::optional<double> median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::string compare_row_header() { return text::join(columns(), ","); }

CompareRow CompareRow::of(const std::string& law, const CompareFlight& f, const Summary& s, Success rule) {
  CompareRow r;
  r.law = law;
  r.flight = f.name;
  r.scenario = f.scenario;
  r.seed = f.cfg.sim.seed;
  r.status = s.status;
  r.success = succeeded(s, rule);
  r.met_target = succeeded(s, Success::met_target);
  r.time_to_target = s.time_to_target;
  r.final_distance = s.final_distance;
  r.peak_effort = s.peak_effort;
  r.integrated_effort = s.integrated_effort;
  r.max_tilt_deg = s.max_tilt_deg;
  r.saturation_time = s.saturation_time;
  r.max_torque_error = s.max_torque_error;
  r.max_thrust_error = s.max_thrust_error;
  r.realizable = s.realizable;
  r.t_end = s.t_end;
  if (s.min_clearance) r.min_clearance = s.min_clearance->m;
  r.reason = csv_quote(s.reason);
  return r;
}

double CompareRow::max_saturation_time() const {
  return *std::max_element(saturation_time.begin(), saturation_time.end());
}

std::string CompareRow::to_text() const {
  std::string r = law + ',' + flight + ',' + scenario + ',' + std::to_string(seed) + ',';
  r += std::string(to_string(status)) + ',';
  r += success ? "1," : "0,";
  r += met_target ? "1," : "0,";
  r += format_number(time_to_target) + ',' + format_number(final_distance) + ',' + format_number(peak_effort) + ',';
  r += format_number(integrated_effort) + ',' + format_number(max_tilt_deg) + ',' + format_number(max_saturation_time()) + ',';
  for (const double t : saturation_time) r += format_number(t) + ',';
  r += format_number(max_torque_error) + ',' + format_number(max_thrust_error) + ',' + (realizable ? "1," : "0,");
  r += format_number(t_end) + ',' + format_number(min_clearance) + ',' + reason;
  return r;
}

CompareRow CompareRow::from_text(std::string_view row) {
  const auto f = split_row(row);
  CompareRow r;
  r.law = f[0];
  r.flight = f[1];
  r.scenario = f[2];
  r.seed = std::stoull(f[3]);
  r.status = parse_flight_status(f[4], "compare");
  r.success = f[5] == "1";
  r.met_target = f[6] == "1";
  r.time_to_target = optional_number(f[7]);
  r.final_distance = number(f[8]);
  r.peak_effort = number(f[9]);
  r.integrated_effort = number(f[10]);
  r.max_tilt_deg = number(f[11]);
  for (std::size_t i = 0; i < 4; ++i) r.saturation_time[i] = number(f[13 + i]);  // f[12]: their max
  r.max_torque_error = number(f[17]);
  r.max_thrust_error = number(f[18]);
  r.realizable = f[19] == "1";
  r.t_end = number(f[20]);
  r.min_clearance = optional_number(f[21]);
  r.reason = f[22];
  return r;
}

CompareLawSummary aggregate_law(const std::string& law, const std::vector<CompareRow>& rows) {
  CompareLawSummary a;
  a.law = law;
  std::vector<double> ttt, dist, peak, integ, tilt, sat, terr;
  for (const auto& r : rows) {
    if (r.law != law) continue;
    ++a.flights;
    a.successes += r.success;
    if (r.time_to_target) ttt.push_back(*r.time_to_target);
    dist.push_back(r.final_distance);
    peak.push_back(r.peak_effort);
    integ.push_back(r.integrated_effort);
    tilt.push_back(r.max_tilt_deg);
    sat.push_back(r.max_saturation_time());
    terr.push_back(r.max_torque_error);
    a.collisions += r.status == FlightStatus::collision;
    a.trapped += r.status == FlightStatus::trapped;
    if (r.min_clearance && (!a.min_clearance || *r.min_clearance < *a.min_clearance)) a.min_clearance = r.min_clearance;
  }
  a.time_to_target = median(ttt);
  a.final_distance = median(dist);
  a.peak_effort = median(peak);
  a.integrated_effort = median(integ);
  a.max_tilt_deg = median(tilt);
  a.saturation_time = median(sat);
  a.max_torque_error = median(terr);
  return a;
}

}  // namespace varp::studies
