#include "varp/sim/flight_obstacles.hpp"

#include <cmath>
#include <string>

#include "varp/model/random.hpp"
#include "varp/sim/number_text.hpp"

namespace varp {

RandomObstacles draw_random_obstacles(const RandomObstacleSpec& spec, std::uint64_t seed) {
  RandomObstacles out;
  if (spec.count <= 0) return out;
  Rng rng(seed);
  const Vec3 d = spec.b_W - spec.a_W;
  const Vec3 e = d.normalized();
  // An orthonormal pair (p1, p2) perpendicular to e: cross e with the axis it is least aligned with.
  Eigen::Index k = 0;
  e.cwiseAbs().minCoeff(&k);
  const Vec3 p1 = e.cross(Vec3::Unit(k)).normalized();
  const Vec3 p2 = e.cross(p1);
  out.spheres.reserve(static_cast<std::size_t>(spec.count));
  for (int i = 0; i < spec.count; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < kRandomObstacleAttempts && !placed; ++attempt) {
      const double u = rng.uniform(0.2, 0.8);
      const double r = spec.spread_m * std::sqrt(rng.uniform());
      const double phi = rng.uniform(0.0, 2.0 * so3::kPi);
      const double radius = rng.uniform(spec.radius_min_m, spec.radius_max_m);
      const Sphere s{spec.a_W + u * d + r * (std::cos(phi) * p1 + std::sin(phi) * p2), radius, spec.Cr, spec.lr_m};
      placed = true;
      for (const Vec3& p : spec.keep_out_W)
        if (!(clearance(s, spec.body_radius_m, p) > 0.0)) placed = false;
      if (placed) out.spheres.push_back(s);
    }
    if (!placed) {
      out.failed = i;
      return out;
    }
  }
  return out;
}

RandomObstacleSpec random_obstacle_spec(const Config& cfg) {
  const ObstacleOptions& o = cfg.obstacles;
  RandomObstacleSpec s;
  s.count = o.random_count;
  s.a_W = cfg.init.q;
  s.b_W = cfg.target.q;
  s.radius_min_m = o.random_radius_min;
  s.radius_max_m = o.random_radius_max;
  s.spread_m = o.random_spread;
  s.Cr = o.Cr;
  s.lr_m = o.lr;
  s.body_radius_m = cfg.vehicle.body_radius;
  s.keep_out_W.push_back(cfg.init.q);
  s.keep_out_W.push_back(cfg.target.q);
  for (const Vec3& p : cfg.target.list) s.keep_out_W.push_back(p);
  return s;
}

std::vector<Sphere> flight_obstacles(const Config& cfg) {
  std::vector<Sphere> all = cfg.obstacles.resolved();
  if (cfg.obstacles.random_count <= 0) return all;
  // No segment (the drone starts at its target: the bare defaults a study starts from): no
  // random sphere, rather than a refusal of every study whose base is the defaults.
  if (!((cfg.target.q - cfg.init.q).norm() > 0.0)) return all;
  const RandomObstacles r = draw_random_obstacles(random_obstacle_spec(cfg), derive_seed(cfg.sim.seed, 5));
  if (r.failed)
    throw ConfigError("--obstacles.random_count: random sphere " + std::to_string(*r.failed + 1) + " of " +
                      std::to_string(cfg.obstacles.random_count) + " found no place in " +
                      std::to_string(kRandomObstacleAttempts) +
                      " draws that leaves the start and the targets outside it (clearance > 0 with "
                      "vehicle.body_radius = " + format_number(cfg.vehicle.body_radius) +
                      " m); lower --obstacles.random_radius_max or raise --obstacles.random_spread (sim.seed = " +
                      std::to_string(cfg.sim.seed) + ")");
  all.insert(all.end(), r.spheres.begin(), r.spheres.end());
  return all;
}

}  // namespace varp
