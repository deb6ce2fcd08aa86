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
/// (start and targets) with the body radius, and the distributions.
struct RandomObstacleSpec {
  int count = 0;
  Vec3 a_W = Vec3::Zero(), b_W = Vec3::Zero();  // segment start (init.q) and end (target.q) (m)
  double radius_min_m = 0.0, radius_max_m = 0.0;
  double spread_m = 0.0;  // largest distance of a centre from the segment (m)
  double Cr = 0.0, lr_m = 1.0;
  double body_radius_m = 0.0;
  std::vector<Vec3> keep_out_W;  // points that must stay outside every sphere (clearance > 0)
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
/// [radius_min, radius_max]; accepted when every keep-out point has clearance > 0.
/// Precondition: a != b.
RandomObstacles draw_random_obstacles(const RandomObstacleSpec& spec, std::uint64_t seed);

/// The random-sphere specification of cfg (obstacles.random_*, init.q, target.q, target.list,
/// vehicle.body_radius, obstacles.Cr, obstacles.lr).
RandomObstacleSpec random_obstacle_spec(const Config& cfg);

/// The obstacles of cfg: obstacles.spheres (resolved) followed by obstacles.random_count random
/// spheres drawn from derive_seed(sim.seed, 5) (none when init.q = target.q: there is no segment
/// to place them along). Throws ConfigError naming
/// --obstacles.random_count when a random sphere finds no place (see validate()).
std::vector<Sphere> flight_obstacles(const Config& cfg);

}  // namespace varp
