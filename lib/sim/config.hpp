// The configuration of one flight: every parameter has a name `section.key` (params.hpp) that is
// the same on the command line (--gains.C1=2) and in an INI file ([gains] C1 = 2).
// Defaults live in the lib/ structs (VehicleParams, Gains) and here; docs/assumptions.md lists them.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "varp/control/se3_gains.hpp"
#include "varp/control/varp_gains.hpp"
#include "varp/lie/types.hpp"
#include "varp/model/disturbance.hpp"
#include "varp/model/obstacles.hpp"
#include "varp/model/targets.hpp"
#include "varp/model/vehicle.hpp"
#include "varp/model/wind.hpp"

namespace varp {

struct ControllerOptions {
  // controller.law: double-varp (eqs. 61-69) | double-varp-damped | so3-varp-full |
  // geometric-se3 (lib/include/varp/laws.hpp).
  std::string law = "double-varp";          // controller.law
  Tau2Frame tau2_frame = Tau2Frame::world;  // controller.tau2_frame: world (eq. 67) | body
  // controller.plant: ideal (the law's thrust and torque act exactly; eq. 68 for double-varp: the
  // paper's experiments) | rotors (allocation, rotor band, motors, eq. 26; plant_loop.hpp).
  std::string plant = "ideal";              // controller.plant
  // Sampled-data control (docs/sampled-data.md): the command is computed at t_k = k / rate from the
  // state the controller sees and held (zero-order hold) until the next; 0 = continuous.
  double rate = 0.0;   // controller.rate (Hz)
  double delay = 0.0;  // controller.delay (s): the command of t_k acts from t_k + delay (needs a rate)
};

/// Gaussian errors of the state a sampled controller sees at each sample (need controller.rate),
/// drawn from derive_seed(sim.seed, 3) (varp/loops/sensor_noise.hpp).
struct SensorOptions {
  double position_sigma = 0.0;  // sensor.position_sigma (m)
  double velocity_sigma = 0.0;  // sensor.velocity_sigma (m/s)
  double attitude_sigma = 0.0;  // sensor.attitude_sigma (rad): a random rotation vector per sample
  double rate_sigma = 0.0;      // sensor.rate_sigma (rad/s)
  bool any() const { return position_sigma > 0.0 || velocity_sigma > 0.0 || attitude_sigma > 0.0 || rate_sigma > 0.0; }
};

/// The controller's own copy of the vehicle parameters (model.*): each unset entry equals the
/// vehicle's, so --vehicle.mass=0.7 alone changes both and --model.mass=0.7 alone makes the
/// controller believe a mass the vehicle does not have (a model mismatch).
struct ModelOverrides {
  std::optional<double> mass, Jx, Jy, Jz, b, gamma, JR, r, g;  // model.<name>, units as vehicle.*
  std::optional<Vec3> drag;                                      // model.drag (kg/s)
};

/// The vehicle as the controller knows it: cfg.vehicle with the model.* overrides applied (the rotor
/// band and motor_tau are the vehicle's: they belong to the plant).
inline VehicleParams model_vehicle(const VehicleParams& v, const ModelOverrides& m) {
  VehicleParams p = v;
  p.mass = m.mass.value_or(v.mass);
  p.Jx = m.Jx.value_or(v.Jx);
  p.Jy = m.Jy.value_or(v.Jy);
  p.Jz = m.Jz.value_or(v.Jz);
  p.b = m.b.value_or(v.b);
  p.gamma = m.gamma.value_or(v.gamma);
  p.JR = m.JR.value_or(v.JR);
  p.r = m.r.value_or(v.r);
  p.g = m.g.value_or(v.g);
  p.drag = m.drag.value_or(v.drag);
  return p;
}

/// Whether the model equals the vehicle in every parameter a controller uses (no mismatch).
inline bool same_model(const VehicleParams& a, const VehicleParams& b) {
  return a.mass == b.mass && a.Jx == b.Jx && a.Jy == b.Jy && a.Jz == b.Jz && a.b == b.b &&
         a.gamma == b.gamma && a.JR == b.JR && a.r == b.r && a.g == b.g && a.drag == b.drag;
}

struct InitialConditions {
  Vec3 q = Vec3::Zero();       // init.q (m), world
  Vec3 v = Vec3::Zero();       // init.v (m/s), world
  Vec3 rotvec = Vec3::Zero();  // init.rotvec (rad): R0 = Exp([[rotvec]])
  Vec3 omega = Vec3::Zero();   // init.omega (rad/s): body angular velocity W0
  // Random initial conditions (init.random = true), drawn from sim.seed, replacing rotvec, omega
  // and v (docs/paper-gaps.md): R0 = Rz(yaw) Exp(tilt * a), a a uniformly random
  // horizontal unit axis, tilt uniform in [0, tilt_max_deg], yaw uniform in
  // [-yaw_max_deg, yaw_max_deg]; omega and v uniform in the balls of radius omega_max and v_max.
  // The yaw range is limited by default: eq. (67) as printed (tau2_frame = world) steers wrongly
  // at large yaw (docs/paper-gaps.md), which the stability study maps instead.
  bool random = false;          // init.random
  double tilt_max_deg = 20.0;   // init.tilt_max_deg (deg)
  double yaw_max_deg = 30.0;    // init.yaw_max_deg (deg), in [0, 180]
  double omega_max = 0.3;       // init.omega_max (rad/s)
  double v_max = 0.3;           // init.v_max (m/s)
};

struct TargetOptions {
  Vec3 q = Vec3(0.0, 0.0, 0.0);   // target.q (m): the first (or only) target
  std::vector<Vec3> list;         // target.list: further targets, in order (m)
  TargetMode mode = TargetMode::fixed;  // target.mode: fixed | on_approach | timed
  double radius = 0.30;           // target.radius (m): on_approach shift radius (Section 3.9)
  std::vector<double> times;      // target.times (s): timed shifts; empty = drawn from the seed
  double gap_min = 8.0;           // target.gap_min (s): random gaps between timed shifts
  double gap_max = 20.0;          // target.gap_max (s)
  /// The final target: the last of the list, or q without one (the point a flight settles to).
  const Vec3& final_target() const { return list.empty() ? q : list.back(); }
};

struct DisturbanceOptions {
  std::vector<Impulse> impulses;  // disturbance.impulses: "t:fx,fy,fz; ..." (s : N)
  double duration = 0.0;          // disturbance.duration (s); 0 = one step sim.dt (eq. 72)
  // Random impulses, appended to `impulses` (make_loop, flight.cpp): drawn from
  // derive_seed(sim.seed, 2), for each one in turn the onset time uniform in
  // [random_t_min, random_t_max], then fx, fy, fz each uniform in [-random_force, random_force]
  // (eq. 72: the paper draws them in [-3.25, 3.25] N); duration as the configured ones.
  int random_count = 0;           // disturbance.random_count
  double random_t_min = 5.0;      // disturbance.random_t_min (s)
  double random_t_max = 30.0;     // disturbance.random_t_max (s)
  double random_force = 3.25;     // disturbance.random_force (N)
};

/// The air the vehicle flies in (varp/model/wind.hpp, docs/wind.md): a steady mean plus Dryden
/// turbulence, one realisation per flight drawn from derive_seed(sim.seed, 4). The drag of both
/// plants acts on the air-relative velocity, -Gamma (v - v_wind(t)).
struct WindOptions {
  Vec3 mean = Vec3::Zero();                 // wind.mean (m/s), world frame
  Turbulence turbulence = Turbulence::none;  // wind.turbulence: none | light | moderate | severe
  // wind.altitude (m): the height of the Dryden scales, fixed for the flight (not the vehicle's
  // changing z, which is a position in the world frame, not a height above ground); the
  // low-altitude model holds for 10 to 1000 ft (3.048 to 304.8 m).
  double altitude = 10.0;
  // wind.speed_floor (m/s): the frozen turbulence passes the vehicle at V = max(|mean|, floor)
  // (time scales L / V); a hovering vehicle in calm mean air still meets gusts.
  double speed_floor = 1.0;
  double grid_dt = 0.02;  // wind.grid_dt (s): the step of the precomputed realisation
  /// Whether any wind blows (else every flight is that of still air, bit for bit).
  bool active() const { return turbulence != Turbulence::none || mean != Vec3::Zero(); }
  /// V = max(|mean|, speed_floor) (m/s).
  double advection_speed() const { return std::max(mean.norm(), speed_floor); }
};

/// One obstacle as configured (obstacles.spheres): its own repulsion strength and range, or
/// (unset) obstacles.Cr and obstacles.lr.
struct SphereSpec {
  Vec3 c_W = Vec3::Zero();   // centre (m), world frame
  double radius_m = 0.0;     // radius (m)
  std::optional<double> Cr;  // (rad/s^2); unset = obstacles.Cr
  std::optional<double> lr;  // (m); unset = obstacles.lr
};

/// Spherical obstacles (docs/obstacles.md): each adds the repulsive sub-potential
/// Cr lr exp(-s / lr) of its clearance s (eq. 19 written for R^3) to the positional field of the
/// VARP laws, and every law's flight is measured against them (min_clearance, collision).
struct ObstacleOptions {
  std::vector<SphereSpec> spheres;  // obstacles.spheres: "x,y,z,radius[,Cr,lr]; ..." (m, rad/s^2, m)
  // Defaults chosen by flights (docs/obstacles.md): with the default gains both double-varp laws
  // pass a sphere of radius 0.5 m set 0.3 m off the line from start to target, and a head-on
  // approach stops short of it, where Cr = 0.5 or lr = 0.5 let the paper's law collide.
  double Cr = 1.0;                  // obstacles.Cr (rad/s^2): strength of a sphere without its own
  double lr = 0.3;                  // obstacles.lr (m): range of a sphere without its own
  // Random spheres (docs/obstacles.md, flight_obstacles): drawn per flight from
  // derive_seed(sim.seed, 5) after the configured ones; each centre at a fraction uniform in
  // [0.2, 0.8] of the straight segment init.q -> target.q plus an offset uniform in the disc of
  // radius random_spread perpendicular to it, its radius uniform in [random_radius_min,
  // random_radius_max]; strength and range obstacles.Cr, obstacles.lr. A draw that puts the start
  // or a target inside it (clearance <= 0 with vehicle.body_radius), nearer a target than
  // random_keep_out or nearer the start than random_start_keep_out, is redrawn.
  int random_count = 0;             // obstacles.random_count
  double random_radius_min = 0.2;   // obstacles.random_radius_min (m)
  double random_radius_max = 0.5;   // obstacles.random_radius_max (m)
  double random_spread = 1.0;       // obstacles.random_spread (m)
  // obstacles.random_keep_out (m): the smallest clearance a random sphere leaves every target;
  // unset = random_keep_out_m(cfg) (flight_obstacles.hpp), at which the random spheres together
  // move the equilibrium at the target by at most sim.arrive_tol / 2.
  std::optional<double> random_keep_out;
  // obstacles.random_start_keep_out (m): the smallest clearance a random sphere leaves the start
  // (0: outside it). A start tilted by init.random's 20 deg accelerates sideways at g tan 20 deg
  // before the attitude levels, and flies into a sphere next to it whatever the gains.
  double random_start_keep_out = 0.0;
  // obstacles.random_separation (m): the smallest gap between the surfaces of two random spheres
  // (0: they may touch or overlap, and then form pockets between them).
  double random_separation = 0.0;
  bool any() const { return !spheres.empty() || random_count > 0; }
  /// The configured spheres with their strengths and ranges resolved (without the random ones:
  /// the obstacles a flight meets are flight_obstacles(cfg), varp/sim/flight_obstacles.hpp).
  std::vector<Sphere> resolved() const {
    std::vector<Sphere> out;
    out.reserve(spheres.size());
    for (const auto& s : spheres) out.push_back(Sphere{s.c_W, s.radius_m, s.Cr.value_or(Cr), s.lr.value_or(lr)});
    return out;
  }
};

/// Forbidden attitudes (docs/obstacles.md): each R_k = Exp([[rotvec_k]]) adds the repulsive
/// sub-potential Cr exp(-d(R, R_k) / lr) (eqs. 17, 19, with C_a = 0; d of eq. 3) to the attitude
/// potential of VARP_1 (eq. 65), pushing along -L_R grad V_r (eq. 25).
struct AttitudeOptions {
  std::vector<Vec3> forbidden;  // attitude.forbidden: rotation vectors "rx,ry,rz; ..." (rad)
  double Cr = 1.0;              // attitude.Cr (rad^2/s^2)
  double lr = 0.2;              // attitude.lr (rad)
  bool any() const { return !forbidden.empty(); }
};

struct SimOptions {
  std::string integrator = "lie-euler";  // sim.integrator
  double dt = 0.01;          // sim.dt (s): step (fixed-step schemes) / initial step (adaptive)
  double tf = 60.0;          // sim.tf (s)
  std::uint64_t seed = 1;    // sim.seed: random target times (and random initial conditions)
  int record_every = 10;     // sim.record_every: a trajectory row every N steps (and the last)
  double arrive_tol = 0.05;  // sim.arrive_tol (m): settled when the distance stays below it
  double max_dist = 1000.0;  // sim.max_dist (m): farther from the target than this = diverged
  // Adaptive schemes (rkmk45, SUNDIALS): tolerances, largest step, chart radius.
  double rtol = 1e-8;        // sim.rtol
  double atol = 1e-10;       // sim.atol
  double dt_max = 0.5;       // sim.dt_max (s)
  double dt_min = 1e-12;     // sim.dt_min (s): an adaptive scheme that needs a smaller step fails
  double psi_max = 1.0;      // sim.psi_max (rad): exponential-coordinate chart re-centred at |psi| = psi_max
  // Trapped (a local minimum of a field with obstacles, docs/obstacles.md): the flight stops when,
  // for the last trap_time seconds, the speed stayed below trap_speed, the distance to the current
  // target above arrive_tol and the obstacles' repulsion cancelled at least half of the attraction.
  // Checked only with obstacles.
  double trap_speed = 0.02;  // sim.trap_speed (m/s)
  double trap_time = 5.0;    // sim.trap_time (s)
};

struct Config {
  VehicleParams vehicle;
  ModelOverrides model;
  Gains gains;
  Se3Gains se3;  // gains.se3_kx, gains.se3_kv, gains.se3_kR, gains.se3_kW (geometric_se3.hpp)
  ControllerOptions controller;
  SensorOptions sensor;
  InitialConditions init;
  TargetOptions target;
  DisturbanceOptions disturbance;
  WindOptions wind;
  ObstacleOptions obstacles;
  AttitudeOptions attitude;
  SimOptions sim;
  std::string scenario;  // catalog entry the config started from ("" = none)
  /// Whether the field has repulsive elements (obstacles or forbidden attitudes): only then do the
  /// VARP laws leave the attractive-only code path.
  bool repulsive() const { return obstacles.any() || attitude.any(); }
};

/// Errors in user input: the message names the option (`--sim.dt`) or file and line.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace varp
