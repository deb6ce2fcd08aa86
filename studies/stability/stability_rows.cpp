// The typed rows of the stability study (stability.hpp) and their codecs: the text of a row is its
// CSV row (numbers as the shortest text that parses back exactly), so from_text(to_text(r)) == r.
#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <stdexcept>
#include <utility>

#include "varp/sim/number_text.hpp"
#include "varp/sim/text.hpp"
#include "varp/studies/stability/row_text.hpp"
#include "varp/studies/stability/stability.hpp"

namespace varp::studies {

namespace {

/// The comma-separated fields of a row, exactly (no trimming), which must number `n`.
std::vector<std::string> fields(std::string_view row, std::size_t n, const char* what) {
  std::vector<std::string> f;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t c = row.find(',', pos);
    f.emplace_back(row.substr(pos, c == std::string_view::npos ? std::string_view::npos : c - pos));
    if (c == std::string_view::npos) break;
    pos = c + 1;
  }
  if (f.size() != n)
    throw std::runtime_error(std::string("stability: malformed ") + what + " row '" + std::string(row) + "'");
  return f;
}

using row_text::num;
using row_text::number;
using row_text::optional_number;
int integer(const std::string& s) { return static_cast<int>(number(s)); }

const char* flag(bool b) { return b ? "1" : "0"; }

Tau2Frame frame_of(const std::string& s) {
  if (s == tau2_frame_text(Tau2Frame::world)) return Tau2Frame::world;
  if (s == tau2_frame_text(Tau2Frame::body)) return Tau2Frame::body;
  throw std::runtime_error("stability: unknown tau2 frame '" + s + "' in a row");
}

HoverMode mode_from(const std::string& s) {
  for (const HoverMode m : {HoverMode::horizontal, HoverMode::yaw, HoverMode::vertical})
    if (s == to_string(m)) return m;
  throw std::runtime_error("stability: unknown mode '" + s + "' in a row");
}

FlightStatus status_from(const std::string& s) {
  for (const FlightStatus st : flight_statuses())
    if (s == to_string(st)) return st;
  throw std::runtime_error("stability: unknown status '" + s + "' in a row");
}

constexpr const char* kAdaptive = "n/a (adaptive)";

}  // namespace

// ---------------------------------------------------------------------------------------------
// drag
// ---------------------------------------------------------------------------------------------

std::string drag_sweep_header() {
  return "variant,kind,gamma,drag_x,drag_y,drag_z,spectral_abscissa,lead_re,lead_im,lead_mode";
}

std::string DragRow::to_text() const {
  return text::join(
      {variant, configured ? "configured" : "isotropic", configured ? "" : num(gamma), num(drag.x()),
       num(drag.y()), num(drag.z()), num(abscissa), num(lead_re), num(lead_im), to_string(lead_mode)},
      ",");
}

DragRow DragRow::from_text(std::string_view row) {
  const auto f = fields(row, 10, "drag_sweep");
  DragRow r;
  r.variant = f[0];
  r.configured = f[1] == "configured";
  r.gamma = r.configured ? 0.0 : number(f[2]);
  r.drag = Vec3(number(f[3]), number(f[4]), number(f[5]));
  r.abscissa = number(f[6]);
  r.lead_re = number(f[7]);
  r.lead_im = number(f[8]);
  r.lead_mode = mode_from(f[9]);
  return r;
}

std::string DragCrossing::to_text() const {
  return text::join(
      {flag(found), num(lo), num(hi), num(abscissa_lo), num(abscissa_hi), num(sweep_lo), num(sweep_hi),
       std::to_string(sign_changes), num(min_abscissa), num(max_abscissa), std::to_string(marginal)},
      ",");
}

DragCrossing DragCrossing::from_text(std::string_view row) {
  const auto f = fields(row, 11, "drag crossing");
  DragCrossing c;
  c.found = f[0] == "1";
  c.lo = number(f[1]);
  c.hi = number(f[2]);
  c.abscissa_lo = number(f[3]);
  c.abscissa_hi = number(f[4]);
  c.sweep_lo = number(f[5]);
  c.sweep_hi = number(f[6]);
  c.sign_changes = integer(f[7]);
  c.min_abscissa = number(f[8]);
  c.max_abscissa = number(f[9]);
  c.marginal = integer(f[10]);
  return c;
}

// ---------------------------------------------------------------------------------------------
// dt
// ---------------------------------------------------------------------------------------------

std::string max_dt_header() {
  return "scheme,dt_stable,dt_unstable,criterion,deviation_stable,failure_unstable,trials,note,predicted_max_dt,"
         "predicted_rho,predicted_note";
}

std::string MaxDtRow::to_text() const {
  if (adaptive) return text::join({scheme, kAdaptive, kAdaptive, criterion, "", "", "0", "", "", "", ""}, ",");
  return text::join({scheme, num(stable), num(unstable), criterion, num(deviation_stable), failure_unstable,
                     std::to_string(trials), note, num(predicted), num(predicted_rho), predicted_note},
                    ",");
}

MaxDtRow MaxDtRow::from_text(std::string_view row) {
  const auto f = fields(row, 11, "max_dt");
  MaxDtRow r;
  r.scheme = f[0];
  r.criterion = f[3];
  r.adaptive = f[1] == kAdaptive;
  if (r.adaptive) return r;
  r.stable = optional_number(f[1]);
  r.unstable = optional_number(f[2]);
  r.deviation_stable = optional_number(f[4]);
  r.failure_unstable = f[5];
  r.trials = integer(f[6]);
  r.note = f[7];
  r.predicted = optional_number(f[8]);
  r.predicted_rho = optional_number(f[9]);
  r.predicted_note = f[10];
  return r;
}

// ---------------------------------------------------------------------------------------------
// rate
// ---------------------------------------------------------------------------------------------

std::string rate_header() {
  return "variant,delay,delay_s,period_stable,period_unstable,criterion,failure_unstable,trials,predicted_period,"
         "predicted_rho,note";
}

std::string RateRow::to_text() const {
  return text::join({variant, to_string(delay), delay == RateDelay::fixed ? num(delay_s) : std::string(),
                     num(stable), num(unstable), criterion, failure_unstable, std::to_string(trials), num(predicted),
                     num(predicted_rho), note},
                    ",");
}

RateRow RateRow::from_text(std::string_view row) {
  const auto f = fields(row, 11, "rate");
  RateRow r;
  r.variant = f[0];
  const RateDelay kinds[] = {RateDelay::none, RateDelay::one_period, RateDelay::fixed};
  const auto k = std::find_if(std::begin(kinds), std::end(kinds), [&](RateDelay d) { return f[1] == to_string(d); });
  if (k == std::end(kinds)) throw std::runtime_error("stability: unknown delay '" + f[1] + "' in a rate row");
  r.delay = *k;
  r.delay_s = r.delay == RateDelay::fixed ? number(f[2]) : 0.0;
  r.stable = optional_number(f[3]);
  r.unstable = optional_number(f[4]);
  r.criterion = f[5];
  r.failure_unstable = f[6];
  r.trials = integer(f[7]);
  r.predicted = optional_number(f[8]);
  r.predicted_rho = optional_number(f[9]);
  r.note = f[10];
  return r;
}

// ---------------------------------------------------------------------------------------------
// gains, basin
// ---------------------------------------------------------------------------------------------

std::string grid_flight_header() {
  return "status,time_to_target,final_distance,peak_effort,realizable,max_tilt_deg,t_end";
}

GridFlight GridFlight::of(const Summary& s) {
  GridFlight g;
  g.status = s.status;
  g.time_to_target = s.time_to_target;
  g.final_distance = s.final_distance;
  g.peak_effort = s.peak_effort;
  g.realizable = s.realizable;
  g.max_tilt_deg = s.max_tilt_deg;
  g.t_end = s.t_end;
  g.met_target = succeeded(s, Success::met_target);
  g.met_target_within_limits = succeeded(s, Success::met_target_within_limits);
  return g;
}

std::string GridFlight::csv() const {
  return text::join({to_string(status), num(time_to_target), num(final_distance), num(peak_effort),
                     flag(realizable), num(max_tilt_deg), num(t_end)},
                    ",");
}

std::string GridFlight::to_text() const {
  return csv() + "," + flag(met_target) + "," + flag(met_target_within_limits);
}

GridFlight GridFlight::from_text(std::string_view text) {
  const auto f = fields(text, 9, "grid flight");
  GridFlight g;
  g.status = status_from(f[0]);
  g.time_to_target = optional_number(f[1]);
  g.final_distance = number(f[2]);
  g.peak_effort = number(f[3]);
  g.realizable = f[4] == "1";
  g.max_tilt_deg = number(f[5]);
  g.t_end = number(f[6]);
  g.met_target = f[7] == "1";
  g.met_target_within_limits = f[8] == "1";
  return g;
}

namespace {
/// The first n fields of a grid row (its point) and the rest (its GridFlight).
std::pair<std::vector<std::string>, std::string_view> split_point(std::string_view row, std::size_t n,
                                                                  const char* what) {
  std::size_t pos = 0;
  for (std::size_t i = 0; i < n; ++i) {
    pos = row.find(',', pos);
    if (pos == std::string_view::npos)
      throw std::runtime_error(std::string("stability: malformed ") + what + " row '" + std::string(row) +
                               "'");
    ++pos;
  }
  return {fields(row.substr(0, pos - 1), n, what), row.substr(pos)};
}
}  // namespace

std::string GainRow::csv() const {
  return text::join({law, tau2_frame_text(tau2_frame), num(x), num(y), flight.csv()}, ",");
}

std::string GainRow::to_text() const {
  return text::join({law, tau2_frame_text(tau2_frame), num(x), num(y), flight.to_text()}, ",");
}

GainRow GainRow::from_text(std::string_view text) {
  const auto [f, flight] = split_point(text, 4, "gain_map");
  GainRow r;
  r.law = f[0];
  r.tau2_frame = frame_of(f[1]);
  r.x = number(f[2]);
  r.y = number(f[3]);
  r.flight = GridFlight::from_text(flight);
  return r;
}

std::string BasinRow::csv() const {
  return text::join({law, tau2_frame_text(tau2_frame), num(yaw_deg), num(tilt_deg), num(omega),
                     flag(flight.met_target_within_limits), flight.csv()},
                    ",");
}

std::string BasinRow::to_text() const {
  return text::join(
      {law, tau2_frame_text(tau2_frame), num(yaw_deg), num(tilt_deg), num(omega), flight.to_text()}, ",");
}

BasinRow BasinRow::from_text(std::string_view text) {
  const auto [f, flight] = split_point(text, 5, "basin");
  BasinRow r;
  r.law = f[0];
  r.tau2_frame = frame_of(f[1]);
  r.yaw_deg = number(f[2]);
  r.tilt_deg = number(f[3]);
  r.omega = number(f[4]);
  r.flight = GridFlight::from_text(flight);
  return r;
}

// ---------------------------------------------------------------------------------------------
// floor
// ---------------------------------------------------------------------------------------------

std::string floor_grid_header() {
  return "plane,x,y,abscissa_x,abscissa_y,abscissa_z,fast_x,linear_estimate," + grid_flight_header();
}

namespace {
/// The fields of a floor row before its flight's.
std::string floor_point(const FloorRow& r) {
  return text::join({r.plane, num(r.x), num(r.y), num(r.abscissa.x()), num(r.abscissa.y()), num(r.abscissa.z()),
                     num(r.fast_x), num(r.estimate)},
                    ",");
}
}  // namespace

std::string FloorRow::csv() const { return floor_point(*this) + "," + flight.csv(); }

std::string FloorRow::to_text() const { return floor_point(*this) + "," + flight.to_text(); }

FloorRow FloorRow::from_text(std::string_view text) {
  const auto [f, flight] = split_point(text, 8, "floor_grid");
  FloorRow r;
  r.plane = f[0];
  r.x = number(f[1]);
  r.y = number(f[2]);
  r.abscissa = Vec3(number(f[3]), number(f[4]), number(f[5]));
  r.fast_x = number(f[6]);
  r.estimate = optional_number(f[7]);
  r.flight = GridFlight::from_text(flight);
  return r;
}

}  // namespace varp::studies
