// The obstacles of a configuration: the spheres a flight's law is repelled by and its metrics are
// measured against (docs/obstacles.md). One function for both, so that the random spheres of
// obstacles.random_* are the same for the controller and for min_clearance / collision.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "varp/model/obstacles.hpp"
#include "varp/sim/config.hpp"

namespace varp {

/// How many draws a random sphere gets before the configuration is refused (each draw that puts
/// the start or a target inside the sphere is repeated).
constexpr int kRandomObstacleAttempts = 1000;

/// What the random spheres are drawn from: the straight segment a -> b, the keep-out points
/// (the start: clearance > 0 and >= start_keep_out_m; the targets: > 0 and >= target_keep_out_m)
/// with the body radius, and the distributions.
struct RandomObstacleSpec {
  int count = 0;
  Vec3 a_W = Vec3::Zero(), b_W = Vec3::Zero();  // segment start (init.q) and end (target.q) (m)
  double radius_min_m = 0.0, radius_max_m = 0.0;
  double spread_m = 0.0;  // largest distance of a centre from the segment (m)
  double Cr = 0.0, lr_m = 1.0;
  double body_radius_m = 0.0;
  std::vector<Vec3> keep_out_W;  // points every sphere leaves a clearance > 0 and >= start_keep_out_m
  std::vector<Vec3> targets_W;   // points every sphere leaves a clearance > 0 and >= target_keep_out_m
  double start_keep_out_m = 0.0, target_keep_out_m = 0.0;
  double separation_m = 0.0;  // smallest gap between the surfaces of two drawn spheres
};

/// The outcome of a draw: the spheres, or the 0-based index of the first sphere that found no
/// place in kRandomObstacleAttempts draws.
struct RandomObstacles {
  std::vector<Sphere> spheres;
  std::optional<int> failed;
};

/// Draw spec.count spheres with Rng(seed): for each in turn, up to kRandomObstacleAttempts times,
/// the fraction u uniform in [0.2, 0.8], the offset's radius spread sqrt(U) and angle 2 pi U' in
/// the plane perpendicular to b - a (area-uniform on the disc), then the radius uniform in
/// [radius_min, radius_max]; accepted when every keep-out point has clearance > 0 and at least
/// start_keep_out_m, every target > 0 and at least target_keep_out_m, and the gap to every
/// sphere drawn before it is at least separation_m (when separation_m > 0).
/// Precondition: a != b.
RandomObstacles draw_random_obstacles(const RandomObstacleSpec& spec, std::uint64_t seed);

/// The clearance (m) at which N = obstacles.random_count spheres of strength obstacles.Cr and
/// range obstacles.lr push the vehicle at a target by C2 arrive_tol / 2 in all:
///   N Cr exp(-k / lr) = C2 arrive_tol / 2   =>   k = lr ln(2 N Cr / (C2 arrive_tol)),
/// or 0 when that is negative (or Cr = 0). Near the target the attraction of eqs. (63), (67) is
/// C2 eps (the Gaussian is 1 to first order), so a push f moves the equilibrium by |f| / C2: with
/// every random sphere at least k from the target, the target stays within arrive_tol / 2 of the
/// equilibrium (docs/obstacles.md). obstacles.random_keep_out, when set, replaces it.
double random_keep_out_m(const Config& cfg);

/// The random-sphere specification of cfg (obstacles.random_*, init.q, target.q, target.list,
/// vehicle.body_radius, obstacles.Cr, obstacles.lr, random_keep_out_m(cfg), random_start_keep_out, random_separation).
RandomObstacleSpec random_obstacle_spec(const Config& cfg);

/// The obstacles of cfg: obstacles.spheres (resolved) followed by obstacles.random_count random
/// spheres drawn from derive_seed(sim.seed, 5) (none when init.q = target.q: there is no segment
/// to place them along). Throws ConfigError naming
/// --obstacles.random_count when a random sphere finds no place (see validate()).
std::vector<Sphere> flight_obstacles(const Config& cfg);

/// cfg with its random spheres drawn once (flight_obstacles) and fixed as configured spheres
/// (random_count = 0): the same obstacles when a study then moves init.q or the targets, from
/// which the draw follows. cfg itself without random spheres.
Config with_fixed_obstacles(const Config& cfg);

}  // namespace varp
