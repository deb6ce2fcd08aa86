#include "varp/sim/summary.hpp"

#include <stdexcept>

namespace varp {

const char* to_string(FlightStatus s) {
  switch (s) {
    case FlightStatus::ok: return "ok";
    case FlightStatus::diverged: return "diverged";
    case FlightStatus::undefined_state: return "undefined_state";
    case FlightStatus::integrator_failure: return "integrator_failure";
    case FlightStatus::collision: return "collision";
    case FlightStatus::trapped: return "trapped";
  }
  return "?";
}

const std::vector<FlightStatus>& flight_statuses() {
  static const std::vector<FlightStatus> all{FlightStatus::ok,        FlightStatus::diverged,
                                             FlightStatus::undefined_state, FlightStatus::integrator_failure,
                                             FlightStatus::collision, FlightStatus::trapped};
  return all;
}

FlightStatus parse_flight_status(const std::string& text, const std::string& context) {
  for (const FlightStatus st : flight_statuses())
    if (text == to_string(st)) return st;
  throw std::runtime_error(context + ": unknown flight status '" + text + "'");
}

namespace {
struct MetricDef {
  const char* name;
  std::optional<double> (*get)(const Summary&);
};
const std::vector<MetricDef>& metric_defs() {
  using O = std::optional<double>;
  static const std::vector<MetricDef> defs{
      {"time_to_target", [](const Summary& s) { return s.time_to_target; }},
      {"first_arrival", [](const Summary& s) { return s.first_arrival; }},
      {"final_distance", [](const Summary& s) { return O(s.final_distance); }},
      {"targets_reached", [](const Summary& s) { return O(s.targets_reached); }},
      {"max_tilt_deg", [](const Summary& s) { return O(s.max_tilt_deg); }},
      {"peak_effort", [](const Summary& s) { return O(s.peak_effort); }},
      {"integrated_effort", [](const Summary& s) { return O(s.integrated_effort); }},
      {"min_rotor_speed", [](const Summary& s) { return O(s.min_rotor_speed); }},
      {"max_rotor_speed", [](const Summary& s) { return O(s.max_rotor_speed); }},
      {"realizable", [](const Summary& s) { return O(s.realizable ? 1.0 : 0.0); }},
      {"unrealizable_time", [](const Summary& s) { return O(s.unrealizable_time); }},
      {"max_hdot_torque", [](const Summary& s) { return O(s.max_hdot_torque); }},
      {"max_orthogonality_defect", [](const Summary& s) { return O(s.max_orthogonality_defect); }},
      {"t_end", [](const Summary& s) { return O(s.t_end); }},
      {"ok", [](const Summary& s) { return O(s.status == FlightStatus::ok ? 1.0 : 0.0); }},
      {"steps", [](const Summary& s) { return O(static_cast<double>(s.steps)); }},
      {"rhs_evals", [](const Summary& s) { return O(static_cast<double>(s.rhs_evals)); }},
      {"saturation_time_1", [](const Summary& s) { return O(s.saturation_time[0]); }},
      {"saturation_time_2", [](const Summary& s) { return O(s.saturation_time[1]); }},
      {"saturation_time_3", [](const Summary& s) { return O(s.saturation_time[2]); }},
      {"saturation_time_4", [](const Summary& s) { return O(s.saturation_time[3]); }},
      {"saturation_time", [](const Summary& s) { return O(s.max_saturation_time()); }},
      {"max_torque_error", [](const Summary& s) { return O(s.max_torque_error); }},
      {"max_thrust_error", [](const Summary& s) { return O(s.max_thrust_error); }},
      {"met_target", [](const Summary& s) { return O(s.met_target() ? 1.0 : 0.0); }},
      {"itae", [](const Summary& s) { return O(s.itae); }},
      {"band_violation", [](const Summary& s) { return O(s.limits.band_violation); }},
      {"min_w2", [](const Summary& s) { return O(s.limits.min_w2); }},
      {"min_r33", [](const Summary& s) { return O(s.limits.min_r33); }},
      {"integrated_rotor_deviation", [](const Summary& s) { return O(s.integrated_rotor_deviation); }},
      {"min_rpm", [](const Summary& s) { return O(s.min_rpm()); }},
      {"max_rpm", [](const Summary& s) { return O(s.max_rpm()); }},
      {"min_clearance", [](const Summary& s) { return s.min_clearance ? O(s.min_clearance->m) : O(); }},
      {"min_forbidden_distance",
       [](const Summary& s) { return s.min_forbidden_distance ? O(s.min_forbidden_distance->rad) : O(); }},
  };
  return defs;
}
}  // namespace

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& d : metric_defs()) v.emplace_back(d.name);
    return v;
  }();
  return names;
}

std::optional<double> summary_metric(const Summary& s, const std::string& name) {
  for (const auto& d : metric_defs())
    if (name == d.name) return d.get(s);
  std::string valid;
  for (const auto& n : metric_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown metric '" + name + "' (valid: " + valid + ")");
}

bool succeeded(const Summary& s, Success rule) {
  const bool met = s.status == FlightStatus::ok && s.time_to_target.has_value();
  return rule == Success::met_target ? met : met && s.realizable;
}

const char* success_definition(Success rule) {
  return rule == Success::met_target ? "status ok and settled (time_to_target set)"
                                     : "status ok, time_to_target set (settled) and realizable";
}

const char* to_string(Success rule) {
  return rule == Success::met_target ? "met_target" : "met_target_within_limits";
}

}  // namespace varp
