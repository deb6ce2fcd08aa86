#include "varp/sim/summary_json.hpp"

#include <string_view>

#include "varp/sim/flight_obstacles.hpp"
#include "varp/sim/json_writer.hpp"
#include "varp/version.hpp"

namespace varp {

namespace {

void vec3_value(JsonWriter& j, const Vec3& v) { j.numbers(v.data(), 3); }

void string_or_null(JsonWriter& j, const std::string& s) {
  if (s.empty())
    j.null();
  else
    j.value(s);
}

}  // namespace

std::string summary_json(const Config& cfg, const Summary& s) {
  JsonWriter j;
  j.begin_object();
  j.key("status").value(to_string(s.status));
  j.key("reason").value(s.reason);
  j.key("t_end").value(s.t_end);
  j.key("time_to_target").value(s.time_to_target);
  j.key("first_arrival").value(s.first_arrival);
  // Under wind only (still-air summaries keep their keys): null before any first arrival.
  if (cfg.wind.active()) {
    j.key("station_keeping");
    if (!s.station_keeping) {
      j.null();
    } else {
      j.begin_object();
      j.key("from_s").value(s.station_keeping->from_s);
      j.key("mean_m").value(s.station_keeping->mean_m);
      j.key("max_m").value(s.station_keeping->max_m);
      j.end_object();
    }
  }
  j.key("final_distance").value(s.final_distance);
  j.key("targets_reached").value(s.targets_reached);
  j.key("max_tilt_deg").value(s.max_tilt_deg);
  j.key("peak_effort").value(s.peak_effort);
  j.key("integrated_effort").value(s.integrated_effort);
  j.key("integrated_rotor_deviation").value(s.integrated_rotor_deviation);
  j.key("min_rotor_speed").value(s.min_rotor_speed);
  j.key("max_rotor_speed").value(s.max_rotor_speed);
  j.key("min_rpm").value(s.min_rpm());
  j.key("max_rpm").value(s.max_rpm());
  j.key("realizable").value(s.realizable);
  j.key("unrealizable_time").value(s.unrealizable_time);
  j.key("max_hdot_torque").value(s.max_hdot_torque);
  j.key("max_orthogonality_defect").value(s.max_orthogonality_defect);
  j.key("law").value(s.law.empty() ? cfg.controller.law : s.law);
  j.key("plant").value(s.plant.empty() ? cfg.controller.plant : s.plant);
  j.key("saturation_time");
  j.numbers(s.saturation_time.data(), 4);
  j.key("max_saturation_time").value(s.max_saturation_time());
  j.key("max_torque_error").value(s.max_torque_error);
  j.key("max_thrust_error").value(s.max_thrust_error);
  j.key("met_target").value(s.met_target());
  j.key("itae").value(s.itae);
  // With obstacles / forbidden attitudes only (other summaries keep their keys).
  if (cfg.obstacles.any()) {
    // The spheres the flight met (flight_obstacles: the configured ones, then the random ones drawn
    // from its seed), so that figures and readers need not redraw them.
    j.key("obstacles").begin_array();
    for (const Sphere& o : flight_obstacles(cfg)) {
      j.begin_object().key("centre");
      j.numbers(o.c_W.data(), 3);
      j.key("radius").value(o.radius_m).key("Cr").value(o.Cr).key("lr").value(o.lr_m).end_object();
    }
    j.end_array();
    j.key("min_clearance");
    if (!s.min_clearance) {
      j.null();
    } else {
      j.begin_object();
      j.key("m").value(s.min_clearance->m);
      j.key("obstacle").value(s.min_clearance->obstacle);
      j.key("t_s").value(s.min_clearance->t_s);
      j.end_object();
    }
  }
  if (cfg.attitude.any()) {
    j.key("min_forbidden_distance");
    if (!s.min_forbidden_distance) {
      j.null();
    } else {
      j.begin_object();
      j.key("rad").value(s.min_forbidden_distance->rad);
      j.key("attitude").value(s.min_forbidden_distance->attitude);
      j.key("t_s").value(s.min_forbidden_distance->t_s);
      j.end_object();
    }
  }
  j.key("band_violation").value(s.limits.band_violation);
  j.key("band_violation_rpm").value(rad_to_rpm(s.limits.band_violation));
  j.key("min_w2").value(s.limits.min_w2);
  j.key("min_r33").value(s.limits.min_r33);
  j.key("steps").value(s.steps);
  j.key("rhs_evals").value(s.rhs_evals);
  j.key("stats").begin_object();
  j.key("steps").value(s.stats.steps);
  j.key("rhs_evals").value(s.stats.rhs_evals);
  j.key("rejected").value(s.stats.rejected);
  j.key("projections").value(s.stats.projections);
  j.key("chart_switches").value(s.stats.chart_switches);
  j.key("t_end").value(s.stats.t_end);
  j.key("stopped").value(s.stats.stopped);
  j.end_object();
  j.key("integrator").value(s.integrator.empty() ? cfg.sim.integrator : s.integrator);
  j.key("init_rotvec");
  vec3_value(j, s.init_rotvec);
  j.key("init_omega");
  vec3_value(j, s.init_omega);
  j.key("init_v");
  vec3_value(j, s.init_v);
  j.key("scenario");
  string_or_null(j, cfg.scenario);
  j.key("version").value(VARP_VERSION);
  if (std::string_view(VARP_BUILD_KIND) != "portable") j.key("build").value(VARP_BUILD_KIND);
  j.key("seed").value(cfg.sim.seed);
  j.end_object();
  return j.str();
}

}  // namespace varp
